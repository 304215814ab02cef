#pragma once
// The primary (30001) and secondary (30002) client interfaces of the emulated controller: a
// client sends URScript; the controller compiles and runs it, replacing the running program.
// On connect the controller sends its version message; afterwards the text messages and
// runtime exceptions of the programs. The robot state packages the real interface streams at
// 10 Hz are not emulated (RTDE carries the state).

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "sim/ur_emulator/controller.hpp"
#include "sim/ur_emulator/socket_server.hpp"

namespace rfgrasp::sim {

class PrimaryServer {
 public:
  static constexpr std::uint8_t kRobotMessage = 20;  ///< primary package type
  static constexpr std::uint8_t kTextType = 0;       ///< robot message types
  static constexpr std::uint8_t kVersionType = 3;
  static constexpr std::uint8_t kRuntimeExceptionType = 10;

  /// Listens on both ports (0: ephemeral) at once; start() begins serving.
  static Expected<std::unique_ptr<PrimaryServer>> create(Controller& controller,
                                                         const std::string& host, int primary_port,
                                                         int secondary_port);
  ~PrimaryServer();

  void start();
  void stop();
  [[nodiscard]] int primaryPort() const;
  [[nodiscard]] int secondaryPort() const;

  // Fault injection.
  void setSilent(bool silent);
  void dropConnections();

 private:
  struct Collector {
    std::string program;  // lines of a def collected until its outer end
    int depth = 0;
  };

  PrimaryServer(Controller& controller, std::unique_ptr<SocketServer> sockets);
  void onData(int conn, std::string& buffer);
  void onMessage(const UrTextMessage& message);
  /// A ROBOT_MESSAGE package of `type` around `body`.
  std::string robotMessage(std::uint8_t type, const std::string& body) const;
  std::string versionMessage() const;

  Controller& controller_;
  std::unique_ptr<SocketServer> sockets_;
  std::mutex mutex_;
  std::map<int, Collector> collectors_;  // I/O thread only
  bool silent_ = false;
};

}  // namespace rfgrasp::sim
