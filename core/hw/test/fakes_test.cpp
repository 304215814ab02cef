#include "core/hw/testing/fakes.hpp"

#include <gtest/gtest.h>

#include "core/hw/trajectory.hpp"

namespace rfgrasp::hw::testing {
namespace {

TEST(FakeArmTest, ExecutesValidTrajectoryAndRefusesInvalidOne) {
  FakeArm arm(JointLimits{});
  JointVector goal = JointVector::Constant(0.3);
  auto result = arm.execute(timeParameterize(JointVector::Zero(), goal, JointLimits{}), nullptr);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, ExecutionResult::Status::kCompleted);
  EXPECT_TRUE(arm.jointState()->q.isApprox(goal));

  // Starts elsewhere than the arm is: refused without motion.
  auto bad = arm.execute(timeParameterize(JointVector::Zero(), goal, JointLimits{}), nullptr);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("current joint state"), std::string::npos);
  EXPECT_EQ(arm.executed().size(), 1u);
}

TEST(FakeArmTest, FaultStopsMotionAndBlocksUntilReset) {
  FakeArm arm(JointLimits{});
  arm.injectFaultOnNextMotion({FaultKind::kProtectiveStop, "collision with table"});
  JointVector goal = JointVector::Constant(0.4);
  auto r = arm.execute(timeParameterize(JointVector::Zero(), goal, JointLimits{}), nullptr);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecutionResult::Status::kFaulted);
  EXPECT_FALSE(arm.jointState()->q.isApprox(goal));
  const JointVector here = arm.jointState()->q;
  auto blocked = arm.execute(timeParameterize(here, goal, JointLimits{}), nullptr);
  ASSERT_FALSE(blocked);
  EXPECT_EQ(blocked.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_TRUE(arm.resetFault());
  EXPECT_TRUE(arm.execute(timeParameterize(here, goal, JointLimits{}), nullptr));
}

TEST(FakeArmTest, LatchedFaultCannotBeReset) {
  FakeArm arm(JointLimits{});
  arm.latchFault({FaultKind::kEmergencyStop, "e-stop engaged"});
  EXPECT_FALSE(arm.resetFault());
  arm.releaseFault();
  EXPECT_TRUE(arm.resetFault());
}

TEST(FakeGripperTest, DetectsObjectOnlyWhenOneIsBetweenFingers) {
  FakeGripper g;
  EXPECT_FALSE(g.close(40.0, 0.1)->object_detected);
  g.setObjectWidth(0.05);
  auto s = g.close(40.0, 0.1);
  EXPECT_TRUE(s->object_detected);
  EXPECT_DOUBLE_EQ(s->width_m, 0.05);
  EXPECT_FALSE(g.open(0.1)->object_detected);
  EXPECT_FALSE(g.close(-1.0, 0.1));
}

TEST(FakeCameraTest, UnavailableWithoutFrames) {
  FakeCamera cam(CameraIntrinsics{});
  auto r = cam.capture();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnavailable);
  cam.push(RgbdFrame{});
  EXPECT_TRUE(cam.capture());
}

TEST(FakeRfReaderTest, ReturnsScriptedCyclesThenEmpty) {
  FakeRfReader reader({{1, geometry::Pose::Identity()}});
  reader.push({TagRead{}});
  EXPECT_EQ(reader.readCycle(0.1)->size(), 1u);
  EXPECT_TRUE(reader.readCycle(0.1)->empty());
  reader.setUnavailable(true);
  EXPECT_FALSE(reader.readCycle(0.1));
}

}  // namespace
}  // namespace rfgrasp::hw::testing
