#pragma once
// The dashboard server (port 29999) of the emulated controller: one text command per line, one
// reply line each, with the replies of an e-Series controller (PolyScope 5).

#include <memory>
#include <mutex>
#include <string>

#include "sim/ur_emulator/controller.hpp"
#include "sim/ur_emulator/socket_server.hpp"

namespace rfgrasp::sim {

class DashboardServer {
 public:
  /// The greeting sent on connect.
  static constexpr std::string_view kGreeting = "Connected: Universal Robots Dashboard Server";
  /// The reply to an action command while the robot is in local control.
  static constexpr std::string_view kNotInRemote =
      "Command is not allowed due to safety reasons, please switch robot to Remote Control mode "
      "and reconnect to port 29999.";

  static Expected<std::unique_ptr<DashboardServer>> create(Controller& controller,
                                                           const std::string& host, int port);
  ~DashboardServer();

  void start();
  void stop();
  [[nodiscard]] int port() const;

  /// The reply (without "\n") the controller gives to one command line; applies its effect.
  /// Public so that tests can check replies without a socket.
  std::string answer(std::string_view command);

  // Fault injection.
  /// No greeting and no replies while set (commands are still carried out).
  void setSilent(bool silent);
  /// Replies leave this many controller seconds late.
  void setReplyDelay(double delay_s);
  void dropConnections();

 private:
  DashboardServer(Controller& controller, std::unique_ptr<SocketServer> sockets);
  void onData(int conn, std::string& buffer);
  void send(int conn, std::string line);

  Controller& controller_;
  std::unique_ptr<SocketServer> sockets_;
  std::mutex mutex_;
  bool silent_ = false;
  double reply_delay_s_ = 0.0;
};

}  // namespace rfgrasp::sim
