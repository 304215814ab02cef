#pragma once
// The RTDE interface (port 30004) of the emulated controller, protocol version 2: protocol and
// controller version requests, output and input recipes, start and pause, data packages both
// ways, and text messages from the controller. Outputs go out at each client's frequency in
// controller time, from the control thread, without waiting on any socket.

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sim/ur_emulator/controller.hpp"
#include "sim/ur_emulator/rtde_fields.hpp"
#include "sim/ur_emulator/socket_server.hpp"

namespace rfgrasp::sim {

/// A malformed package the emulator can send to its clients (fault injection).
enum class MalformedRtde {
  kTruncatedData,  ///< a data package shorter than the client's output recipe
  kBadSize,        ///< a header whose size is smaller than the header itself
  kUnknownType,    ///< a package of a type RTDE does not define
  kUnknownRecipe,  ///< a data package naming a recipe id the client never set up
};

class RtdeServer {
 public:
  /// The package types of RTDE.
  static constexpr std::uint8_t kRequestProtocolVersion = 86;  // 'V'
  static constexpr std::uint8_t kGetUrControlVersion = 118;    // 'v'
  static constexpr std::uint8_t kTextMessage = 77;             // 'M'
  static constexpr std::uint8_t kDataPackage = 85;             // 'U'
  static constexpr std::uint8_t kSetupOutputs = 79;            // 'O'
  static constexpr std::uint8_t kSetupInputs = 73;             // 'I'
  static constexpr std::uint8_t kStart = 83;                   // 'S'
  static constexpr std::uint8_t kPause = 80;                   // 'P'

  /// Listens at once; start() begins serving. Registers with the controller for its state
  /// and messages (call before the controller starts).
  static Expected<std::unique_ptr<RtdeServer>> create(Controller& controller,
                                                      const std::string& host, int port);
  ~RtdeServer();

  void start();
  void stop();
  [[nodiscard]] int port() const;
  [[nodiscard]] int clientCount() const;

  // Fault injection.
  /// No packages at all (data, replies, messages) while set; sockets stay open.
  void setSilent(bool silent);
  /// Replies to requests leave this many controller seconds late.
  void setReplyDelay(double delay_s);
  void sendMalformed(MalformedRtde kind);
  /// `count` text messages to every client at once.
  void floodTextMessages(int count, UrMessageLevel level);
  void dropConnections();

 private:
  struct OutputRecipe {
    std::uint8_t id = 0;
    double frequency_hz = 125.0;
    std::vector<RtdeField> fields;
    std::size_t payload_size = 0;
  };
  struct InputRecipe {
    std::vector<RtdeField> fields;
    std::size_t payload_size = 0;
  };
  struct Session {
    bool negotiated = false;
    bool started = false;
    std::optional<OutputRecipe> output;
    std::map<std::uint8_t, InputRecipe> inputs;
    std::uint8_t next_output_id = 1;
    std::uint8_t next_input_id = 1;
    double next_publish_s = 0.0;
    bool warned_paused_input = false;
  };

  RtdeServer(Controller& controller, std::unique_ptr<SocketServer> sockets);
  void onData(int conn, std::string& buffer);
  void onDisconnect(int conn);
  void handle(int conn, std::uint8_t type, std::string_view payload);
  void setupOutputs(int conn, Session& s, std::string_view payload);
  void setupInputs(int conn, Session& s, std::string_view payload);
  void dataPackage(int conn, Session& s, std::string_view payload);
  void publish(const UrControllerState& state);
  void broadcast(const UrTextMessage& message);
  /// A reply to a request (subject to silence and the reply delay).
  void reply(int conn, std::uint8_t type, const std::string& payload);
  /// A text message to one client (subject to silence only).
  void message(int conn, std::string_view text, UrMessageLevel level,
               std::string_view source = "RTDE");

  Controller& controller_;
  std::unique_ptr<SocketServer> sockets_;
  mutable std::mutex mutex_;
  std::map<int, Session> sessions_;
  std::map<std::string, int> input_owner_;  // input field -> the connection that writes it
  bool silent_ = false;
  double reply_delay_s_ = 0.0;
};

/// A framed RTDE package: uint16 size (header included), uint8 type, payload.
std::string rtdePackage(std::uint8_t type, std::string_view payload);

}  // namespace rfgrasp::sim
