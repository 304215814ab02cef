#pragma once
// The driver's tests run it against the protocol emulator; these set both up with timeouts
// short enough for a fast suite.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/hw/testing/fakes.hpp"
#include "drivers/robotiq/gripper.hpp"
#include "sim/robotiq_emulator/robotiq_emulator.hpp"

namespace rfgrasp::drivers::robotiq::testing {

inline Robotiq2F85Options fastOptions() {
  Robotiq2F85Options o;
  o.response_timeout_s = 0.1;
  o.activation_timeout_s = 2.0;
  o.motion_timeout_s = 2.0;
  o.poll_period_s = 0.002;
  return o;
}

inline Robotiq2F85Options tcpOptions(int port) {
  Robotiq2F85Options o = fastOptions();
  o.transport = TcpTransport{"127.0.0.1", port};
  return o;
}

inline Robotiq2F85Options rtuOptions(const std::string& device) {
  Robotiq2F85Options o = fastOptions();
  o.transport = RtuTransport{device};
  return o;
}

/// Whether `text` contains `part`, with the text in the failure message.
inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

/// Polls `done` until it holds or `timeout` passes; whether it held.
template <typename Done>
bool eventually(Done done, std::chrono::milliseconds timeout = std::chrono::seconds(2)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

/// An emulator over a fake gripper, and the driver connected to it.
class RobotiqDriverTest : public ::testing::Test {
 protected:
  void startEmulator(sim::RobotiqEmulatorOptions options = {}) {
    auto e = sim::RobotiqEmulator::start(fake_, options);
    ASSERT_TRUE(e) << e.error().message;
    emulator_ = std::move(*e);
  }
  void connectTcp() {
    auto g = Robotiq2F85::connect(tcpOptions(emulator_->tcpPort()));
    ASSERT_TRUE(g) << g.error().message;
    gripper_ = std::move(*g);
  }
  void connectRtu() {
    auto g = Robotiq2F85::connect(rtuOptions(emulator_->rtuDevice()));
    ASSERT_TRUE(g) << g.error().message;
    gripper_ = std::move(*g);
  }

  // The fake's next close stalls at this width; set through the emulator, whose worker calls it.
  void setObjectWidth(double width_m) {
    emulator_->model().withBackend([&](hw::Gripper&) { fake_.setObjectWidth(width_m); });
  }

  hw::testing::FakeGripper fake_;
  std::unique_ptr<sim::RobotiqEmulator> emulator_;
  std::unique_ptr<Robotiq2F85> gripper_;  // disconnects before the emulator stops
};

}  // namespace rfgrasp::drivers::robotiq::testing
