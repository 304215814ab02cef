#pragma once
// A client of a UR controller's RTDE interface (TCP 30004): protocol negotiation, recipe setup,
// start/pause, and the data package stream. Blocking calls with deadlines; one thread receives,
// any thread may send.

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/ur/rtde_protocol.hpp"
#include "drivers/ur/tcp_stream.hpp"

namespace rfgrasp::drivers::ur {

class RtdeClient {
 public:
  /// Called with each text message the controller sends (exceptions, errors, warnings, info).
  using TextSink = std::function<void(const rtde::TextMessage&)>;

  static Expected<std::unique_ptr<RtdeClient>> connect(const std::string& host, int port,
                                                       double timeout_s, TextSink sink);
  /// Requests protocol version 2; an error when the controller refuses it (a CB-series
  /// controller older than 3.2 speaks version 1 only).
  Expected<void> negotiate(double timeout_s);
  Expected<rtde::ControllerVersion> controllerVersion(double timeout_s);
  /// Sets up the output recipe at `frequency_hz` (the controller's 500 Hz at most on e-Series).
  Expected<rtde::Recipe> setupOutputs(double frequency_hz, const std::vector<std::string>& names,
                                      double timeout_s);
  Expected<rtde::Recipe> setupInputs(const std::vector<std::string>& names, double timeout_s);
  Expected<void> start(double timeout_s);
  Expected<void> pause(double timeout_s);
  /// The next data package of the output recipe, decoded; kUnavailable when none comes within
  /// `timeout_s`, kParse or kIo when the stream is broken (reconnect).
  Expected<std::vector<rtde::Value>> receiveData(double timeout_s);
  /// Sends an input data package of the input recipe.
  Expected<void> send(std::span<const rtde::Value> inputs, double timeout_s);
  /// Ends the connection; a receive blocked in another thread returns an error.
  void shutdown();
  [[nodiscard]] const std::string& peer() const { return stream_.peer(); }

 private:
  RtdeClient(TcpStream stream, TextSink sink)
      : stream_(std::move(stream)), sink_(std::move(sink)) {}
  Expected<rtde::Packet> nextPacket(double timeout_s);
  Expected<rtde::Packet> request(rtde::Type type, std::span<const std::uint8_t> payload,
                                 double timeout_s);
  Expected<void> write(rtde::Type type, std::span<const std::uint8_t> payload, double timeout_s);

  TcpStream stream_;
  TextSink sink_;
  rtde::Framer framer_;
  rtde::Recipe outputs_, inputs_;
  std::mutex write_mutex_;
};

}  // namespace rfgrasp::drivers::ur
