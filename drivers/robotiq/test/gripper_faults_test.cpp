// The driver's error paths against the emulator's fault injection, and its option checks.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "drivers/robotiq/gripper.hpp"
#include "drivers/robotiq/test/test_support.hpp"

namespace rfgrasp::drivers::robotiq {
namespace {

using testing::contains;
using testing::RobotiqDriverTest;

TEST_F(RobotiqDriverTest, AFaultDuringAMotionIsADeviceFaultNamingTheCode) {
  startEmulator();
  connectTcp();
  emulator_->model().faultNextMotion(0x0E);
  auto st = gripper_->close(100.0, 0.1);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_EQ(st->fault.kind, hw::FaultKind::kDevice);
  EXPECT_TRUE(contains(st->fault.message, "gFLT 0x0E (overcurrent triggered)"));
  auto polled = gripper_->state();
  ASSERT_TRUE(polled);
  EXPECT_EQ(polled->fault.kind, hw::FaultKind::kDevice);
  // The fault holds until a reactivation: motions are refused, the way the sim cell does.
  auto refused = gripper_->open(0.1);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_TRUE(contains(refused.error().message, "gripper fault: gFLT 0x0E"));
  // Reconnecting resets and reactivates the gripper, which clears the fault.
  gripper_.reset();
  connectTcp();
  auto cleared = gripper_->state();
  ASSERT_TRUE(cleared);
  EXPECT_FALSE(cleared->fault.active()) << cleared->fault.message;
  EXPECT_TRUE(gripper_->open(0.1));
}

TEST_F(RobotiqDriverTest, AStandingFaultShowsInTheState) {
  startEmulator();
  connectRtu();
  emulator_->model().setDeviceFault(0x0A);
  auto st = gripper_->state();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->fault.kind, hw::FaultKind::kDevice);
  EXPECT_TRUE(contains(st->fault.message, "gFLT 0x0A (supply under the minimum"));
  auto refused = gripper_->close(40.0, 0.1);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
}

TEST_F(RobotiqDriverTest, ASilentGripperTimesOutNamingTheOperation) {
  startEmulator();
  connectTcp();
  emulator_->setSilent(true);
  auto st = gripper_->state();
  ASSERT_TRUE(st);  // a state with a communication fault, the last reading kept
  EXPECT_EQ(st->fault.kind, hw::FaultKind::kCommunication);
  EXPECT_TRUE(contains(st->fault.message, "reading the gripper status (register 0x07D0)"));
  EXPECT_TRUE(contains(st->fault.message, "timed out"));
  EXPECT_DOUBLE_EQ(st->width_m, 0.085);
  auto closed = gripper_->close(40.0, 0.1);
  ASSERT_FALSE(closed);
  EXPECT_EQ(closed.error().code, ErrorCode::kUnavailable);
  EXPECT_TRUE(contains(closed.error().message, "timed out"));
  emulator_->setSilent(false);
  auto back = gripper_->state();
  ASSERT_TRUE(back);
  EXPECT_FALSE(back->fault.active()) << back->fault.message;
}

TEST_F(RobotiqDriverTest, ASilentRtuLineFailsTheConnect) {
  startEmulator();
  emulator_->setSilent(true);
  auto g = Robotiq2F85::connect(testing::rtuOptions(emulator_->rtuDevice()));
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().code, ErrorCode::kUnavailable);
  EXPECT_TRUE(contains(g.error().message, "reading the gripper status (register 0x07D0) on " +
                                              emulator_->rtuDevice()));
}

TEST_F(RobotiqDriverTest, ADroppedConnectionIsUnavailableThenReconnects) {
  startEmulator();
  connectTcp();
  emulator_->dropConnections();
  auto closed = gripper_->close(40.0, 0.1);
  ASSERT_FALSE(closed);
  EXPECT_EQ(closed.error().code, ErrorCode::kUnavailable);
  EXPECT_TRUE(contains(closed.error().message, "127.0.0.1:"));
  // The next transaction reconnects.
  auto again = gripper_->close(40.0, 0.1);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_FALSE(again->object_detected);
}

TEST_F(RobotiqDriverTest, SlowRepliesWithinTheTimeoutAreFineBeyondItAreNot) {
  startEmulator();
  connectRtu();
  emulator_->setReplyDelay(0.03);
  auto st = gripper_->state();
  ASSERT_TRUE(st);
  EXPECT_FALSE(st->fault.active()) << st->fault.message;
  emulator_->setReplyDelay(0.3);
  st = gripper_->state();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->fault.kind, hw::FaultKind::kCommunication);
  emulator_->setReplyDelay(0.0);
  // The late reply is flushed before the next request.
  ASSERT_TRUE(testing::eventually([&] {
    auto s = gripper_->state();
    return s && !s->fault.active();
  }));
}

TEST_F(RobotiqDriverTest, MalformedRepliesAreErrorsOverBothTransports) {
  using sim::ReplyCorruption;
  startEmulator();
  auto tcp = Robotiq2F85::connect(testing::tcpOptions(emulator_->tcpPort()));
  ASSERT_TRUE(tcp) << tcp.error().message;
  auto rtu = Robotiq2F85::connect(testing::rtuOptions(emulator_->rtuDevice()));
  ASSERT_TRUE(rtu) << rtu.error().message;
  const std::vector<std::pair<Robotiq2F85*, ReplyCorruption>> cases = {
      {rtu->get(), ReplyCorruption::kCorrupted},
      {rtu->get(), ReplyCorruption::kTruncated},
      {rtu->get(), ReplyCorruption::kWrongUnitId},
      {tcp->get(), ReplyCorruption::kCorrupted},
      {tcp->get(), ReplyCorruption::kTruncated},
      {tcp->get(), ReplyCorruption::kWrongTransactionId},
  };
  for (const auto& [g, corruption] : cases) {
    const auto which = fmt::format("{} corruption {}", g == rtu->get() ? "rtu" : "tcp",
                                   static_cast<int>(corruption));
    emulator_->setCorruption(corruption);
    auto st = g->state();
    ASSERT_TRUE(st) << which;
    EXPECT_EQ(st->fault.kind, hw::FaultKind::kCommunication) << which;
    EXPECT_TRUE(contains(st->fault.message, "reading the gripper status")) << which;
    auto closed = g->close(40.0, 0.1);
    ASSERT_FALSE(closed) << which;
    EXPECT_EQ(closed.error().code, ErrorCode::kUnavailable) << which;
    emulator_->setCorruption(ReplyCorruption::kNone);
    ASSERT_TRUE(testing::eventually([&] {
      auto s = g->state();
      return s && !s->fault.active();
    })) << which;
  }
  // libmodbus does not compare a TCP reply's unit id with the request's: the reply's data is
  // taken as it is. What matters here is that nothing breaks.
  emulator_->setCorruption(ReplyCorruption::kWrongUnitId);
  EXPECT_TRUE(tcp->get()->state());
}

TEST_F(RobotiqDriverTest, AnActivationThatNeverCompletesTimesOut) {
  sim::RobotiqEmulatorOptions o;
  o.model.activation_time_s = 60.0;
  startEmulator(o);
  auto options = testing::tcpOptions(emulator_->tcpPort());
  options.activation_timeout_s = 0.1;
  auto g = Robotiq2F85::connect(options);
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().code, ErrorCode::kUnavailable);
  EXPECT_TRUE(contains(g.error().message, "did not finish its activation within 0.1 s"));
}

TEST(RobotiqOptionsTest, BadOptionsNameTheField) {
  const auto check = [](Robotiq2F85Options o, const std::string& field) {
    auto g = Robotiq2F85::connect(o);
    ASSERT_FALSE(g) << field;
    EXPECT_EQ(g.error().code, ErrorCode::kInvalidArgument) << field;
    EXPECT_TRUE(contains(g.error().message, field));
  };
  Robotiq2F85Options o = testing::rtuOptions("/dev/ttyUSB0");
  std::get<RtuTransport>(o.transport).parity = 'X';
  check(o, "rtu.parity 'X'");
  o = testing::rtuOptions("/dev/ttyUSB0");
  std::get<RtuTransport>(o.transport).baud = 0;
  check(o, "rtu.baud");
  o = testing::rtuOptions("");
  check(o, "rtu.device");
  o = testing::rtuOptions("/dev/ttyUSB0");
  std::get<RtuTransport>(o.transport).stop_bits = 3;
  check(o, "rtu.stop_bits");
  o = testing::tcpOptions(70000);
  check(o, "tcp.port 70000");
  o = testing::tcpOptions(502);
  std::get<TcpTransport>(o.transport).host.clear();
  check(o, "tcp.host");
  o = testing::tcpOptions(502);
  o.unit_id = 300;
  check(o, "unit_id 300");
  o = testing::tcpOptions(502);
  o.motion_timeout_s = -1.0;
  check(o, "motion_timeout_s");
  o = testing::tcpOptions(502);
  o.response_timeout_s = 0.0;
  check(o, "response_timeout_s");
}

TEST(RobotiqOptionsTest, AMissingSerialPortIsUnavailable) {
  auto g = Robotiq2F85::connect(testing::rtuOptions("/dev/rfgrasp-no-such-port"));
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().code, ErrorCode::kUnavailable);
  EXPECT_TRUE(contains(g.error().message, "/dev/rfgrasp-no-such-port"));
}

}  // namespace
}  // namespace rfgrasp::drivers::robotiq
