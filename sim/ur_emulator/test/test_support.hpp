#pragma once
// Shared pieces of the emulator's tests: a simulated cell, raw TCP clients that speak the UR
// protocols with their own byte handling (not the emulator's codec), and deadline polling.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/drivers/sim_cell.hpp"
#include "sim/ur_emulator/ur_emulator.hpp"

namespace rfgrasp::sim::test {

/// The cell of sim/drivers' tests: one box on the table, the arm above it looking down.
struct TestCell {
  std::optional<robot::RobotModel> robot;
  Scene scene;
  std::unique_ptr<SimCell> cell;
};
TestCell makeTestCell();

/// The arm's start pose in makeTestCell().
JointVector testStartQ();

/// Polls `done` until it holds or `timeout_s` of wall time pass.
bool waitFor(const std::function<bool()>& done, double timeout_s = 10.0);

// Big-endian helpers written for the tests alone.
std::string be16(std::uint16_t v);
std::string be32(std::uint32_t v);
std::string beF64(double v);
std::uint16_t readBe16(std::string_view s, std::size_t at);
std::uint32_t readBe32(std::string_view s, std::size_t at);
double readBeF64(std::string_view s, std::size_t at);

/// A blocking TCP client with deadline-bounded reads.
class RawClient {
 public:
  explicit RawClient(int port);
  ~RawClient();
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;
  [[nodiscard]] bool connected() const { return fd_ >= 0; }
  bool sendBytes(std::string_view bytes);
  /// Reads until `n` bytes are buffered or the deadline passes; false on timeout or close.
  bool fill(std::size_t n, double timeout_s);
  /// True once the peer has closed the connection (within `timeout_s`).
  bool waitClosed(double timeout_s);
  std::string& buffer() { return buf_; }

 private:
  int fd_ = -1;
  std::string buf_;
  bool closed_ = false;
};

/// An RTDE package as the tests see it.
struct RtdePacket {
  std::uint8_t type = 0;
  std::string payload;
};

/// An RTDE client on RawClient.
class RtdeClient {
 public:
  explicit RtdeClient(int port) : raw_(port) {}
  [[nodiscard]] bool connected() const { return raw_.connected(); }
  bool send(std::uint8_t type, std::string_view payload);
  /// The next package of any type.
  std::optional<RtdePacket> receive(double timeout_s = 5.0);
  /// The next package of `type`, skipping others (text messages are kept in messages()).
  std::optional<RtdePacket> receiveType(std::uint8_t type, double timeout_s = 5.0);
  /// Request + reply.
  std::optional<RtdePacket> request(std::uint8_t type, std::string_view payload,
                                    double timeout_s = 5.0);
  /// Negotiates protocol 2; true when accepted.
  bool negotiate();
  /// Output setup; returns the reply payload (recipe id, types).
  std::optional<RtdePacket> setupOutputs(double frequency_hz, const std::string& names);
  std::optional<RtdePacket> setupInputs(const std::string& names);
  bool start();
  /// Text messages received so far (message text).
  std::vector<std::string>& messages() { return messages_; }
  RawClient& raw() { return raw_; }

 private:
  RawClient raw_;
  std::vector<std::string> messages_;
};

/// A dashboard client: reads the greeting, then one reply line per command.
class DashboardClient {
 public:
  explicit DashboardClient(int port) : raw_(port) {}
  std::optional<std::string> readLine(double timeout_s = 5.0);
  std::optional<std::string> command(const std::string& cmd, double timeout_s = 5.0);
  RawClient& raw() { return raw_; }

 private:
  RawClient raw_;
};

/// The control program the UR driver sends (registers 24..29, heartbeat on int 24).
std::string driverProgram();

/// An emulator on ephemeral ports over a fresh test cell.
class EmulatorTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  /// Options for the emulator SetUp() starts; override before calling SetUp().
  virtual UrEmulatorOptions options() const;
  UrEmulator& emu() { return *emulator_; }
  /// Sends a script over the secondary interface.
  void sendScript(const std::string& script);
  TestCell cell_;
  std::unique_ptr<UrEmulator> emulator_;
};

}  // namespace rfgrasp::sim::test
