// The driver against the protocol emulator: activation over both transports and the motions.
#include "drivers/robotiq/gripper.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drivers/robotiq/test/test_support.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/drivers/testing/one_box_scene.hpp"

namespace rfgrasp::drivers::robotiq {
namespace {

using testing::eventually;
using testing::RobotiqDriverTest;

TEST_F(RobotiqDriverTest, ActivatesOverTcp) {
  startEmulator();
  connectTcp();
  const Status s = gripper_->lastStatus();
  EXPECT_TRUE(s.activated);
  EXPECT_TRUE(s.activationComplete());
  auto st = gripper_->state();
  ASSERT_TRUE(st);
  EXPECT_FALSE(st->fault.active()) << st->fault.message;
  EXPECT_DOUBLE_EQ(st->width_m, 0.085);
}

TEST_F(RobotiqDriverTest, ActivatesAndClosesOverRtu) {
  startEmulator();
  connectRtu();
  EXPECT_TRUE(gripper_->lastStatus().activationComplete());
  auto st = gripper_->close(40.0, 0.1);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_FALSE(st->object_detected);
  EXPECT_LT(st->width_m, 0.001);
}

TEST_F(RobotiqDriverTest, AnActivatedGripperIsLeftAsItIs) {
  startEmulator();
  connectTcp();
  ASSERT_TRUE(gripper_->close(40.0, 0.1));
  gripper_.reset();
  connectTcp();  // a reset and activation would have cleared gGTO and gOBJ
  const Status s = gripper_->lastStatus();
  EXPECT_TRUE(s.go_to);
  EXPECT_EQ(s.objectStatus(), ObjectStatus::kAtRequested);
  EXPECT_EQ(s.position, 255);
}

TEST_F(RobotiqDriverTest, OpensFully) {
  startEmulator();
  connectTcp();
  ASSERT_TRUE(gripper_->close(40.0, 0.1));
  auto st = gripper_->open(0.15);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_FALSE(st->object_detected);
  EXPECT_DOUBLE_EQ(st->width_m, gripper_->maxWidth_m());
  EXPECT_FALSE(st->fault.active());
}

TEST_F(RobotiqDriverTest, ClosesOnNothing) {
  startEmulator();
  connectTcp();
  auto st = gripper_->close(235.0, 0.02);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_FALSE(st->object_detected);
  EXPECT_NEAR(st->width_m, 0.0, 1e-3);
}

TEST_F(RobotiqDriverTest, ClosesOnAnObject) {
  startEmulator();
  connectTcp();
  setObjectWidth(0.04);
  auto st = gripper_->close(60.0, 0.1);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_TRUE(st->object_detected);
  EXPECT_NEAR(st->width_m, 0.04, 0.0005);  // one position count is 0.33 mm
  auto again = gripper_->state();
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->object_detected);
  EXPECT_GT(gripper_->lastStatus().current, 0);
}

TEST_F(RobotiqDriverTest, ClosingTwiceMovesTwice) {
  startEmulator();
  connectTcp();
  ASSERT_TRUE(gripper_->close(40.0, 0.1));
  setObjectWidth(0.03);
  auto st = gripper_->close(40.0, 0.1);  // the same rPR again: rGTO must fall and rise
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_TRUE(st->object_detected);
  EXPECT_EQ(emulator_->model().motionCount(), 2);
}

TEST_F(RobotiqDriverTest, RefusesForcesAndSpeedsOutsideTheRange) {
  startEmulator();
  connectTcp();
  const std::uint64_t before = emulator_->requestCount();
  auto weak = gripper_->close(10.0, 0.1);
  ASSERT_FALSE(weak);
  EXPECT_EQ(weak.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(weak.error().message, "grip force 10 N is outside the gripper's range [20, 235] N");
  auto fast = gripper_->open(0.5);
  ASSERT_FALSE(fast);
  EXPECT_EQ(fast.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(fast.error().message,
            "finger speed 0.5 m/s is outside the gripper's range [0.02, 0.15] m/s");
  auto slow = gripper_->close(40.0, 0.01);
  ASSERT_FALSE(slow);
  EXPECT_EQ(slow.error().message,
            "finger speed 0.01 m/s is outside the gripper's range [0.02, 0.15] m/s");
  EXPECT_EQ(emulator_->requestCount(), before);  // nothing reached the bus
}

TEST_F(RobotiqDriverTest, StateIsServedWhileAMotionWaits) {
  sim::RobotiqEmulatorOptions o;
  o.model.motion_time_s = 0.5;
  startEmulator(o);
  connectTcp();
  std::atomic<bool> closed{false};
  std::thread closer([&] {
    EXPECT_TRUE(gripper_->close(40.0, 0.1));
    closed = true;
  });
  // The backend has moved; gOBJ reads 0 for the rest of the motion time.
  ASSERT_TRUE(eventually([&] { return emulator_->model().motionCount() == 1; }));
  auto st = gripper_->state();
  const bool during = !closed.load();
  closer.join();
  ASSERT_TRUE(st);
  EXPECT_FALSE(st->fault.active()) << st->fault.message;
  EXPECT_TRUE(during) << "state() waited for the whole motion";
  EXPECT_EQ(gripper_->lastStatus().objectStatus(), ObjectStatus::kAtRequested);
}

// The emulator over the simulated cell's gripper: the fingers close in the air above the table.
TEST(RobotiqSimCellTest, ClosesOnNothingInTheSimulatedCell) {
  auto robot = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                           "/configs/robots/ur5e_cell.urdf");
  ASSERT_TRUE(robot) << robot.error().message;
  const sim::Scene scene = sim::testing::oneBoxScene("robotiq-emulator-test");
  auto cell = sim::SimCell::create(scene, *robot, sim::SimCellOptions{});
  ASSERT_TRUE(cell) << cell.error().message;
  auto emulator = sim::RobotiqEmulator::start((*cell)->gripper(), {});
  ASSERT_TRUE(emulator) << emulator.error().message;
  auto gripper = Robotiq2F85::connect(testing::tcpOptions((*emulator)->tcpPort()));
  ASSERT_TRUE(gripper) << gripper.error().message;
  auto st = (*gripper)->close(40.0, 0.1);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_FALSE(st->object_detected);
  EXPECT_NEAR(st->width_m, 0.0, 1e-3);
  auto truth = (*cell)->gripper().state();
  ASSERT_TRUE(truth);
  EXPECT_NEAR(truth->width_m, st->width_m, 1e-3);
  EXPECT_FALSE((*cell)->groundTruth().held_group.has_value());
}

}  // namespace
}  // namespace rfgrasp::drivers::robotiq
