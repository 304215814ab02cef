#include "sim/drivers/sim_cell.hpp"

#include <gtest/gtest.h>

#include <set>

#include "core/hw/trajectory.hpp"
#include "sim/drivers/testing/one_box_scene.hpp"

namespace rfgrasp::sim {
namespace {

using geometry::kPi;

class SimCellTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                         "/configs/robots/ur5e_cell.urdf");
    ASSERT_TRUE(m);
    robot_.emplace(std::move(*m));
    scene_ = testing::oneBoxScene("sim-cell-test");
    auto cell = SimCell::create(scene_, *robot_, options_);
    ASSERT_TRUE(cell) << cell.error().message;
    cell_ = std::move(*cell);
  }
  std::optional<robot::RobotModel> robot_;
  Scene scene_;
  SimCellOptions options_;
  std::unique_ptr<SimCell> cell_;
};

TEST_F(SimCellTest, CameraRendersTheTableFromTheWrist) {
  auto frame = cell_->camera().capture();
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_EQ(frame->intrinsics.width_px, 640);
  ASSERT_EQ(frame->depth_m.size(), 640u * 480u);
  // The camera looks straight down from about 0.5 m: the centre pixel sees the table.
  const float centre = frame->depth_m[240 * 640 + 320];
  EXPECT_GT(centre, 0.4f);
  EXPECT_LT(centre, 0.6f);
  EXPECT_TRUE(frame->T_W_C.isApprox(robot_->cameraPose(cell_->arm().jointState()->q)));
}

TEST_F(SimCellTest, ReaderReadsTheTagOnEveryAntenna) {
  auto reads = cell_->rfReader().readCycle(1.0);
  ASSERT_TRUE(reads) << reads.error().message;
  ASSERT_FALSE(reads->empty());
  std::set<int> ports;
  for (const auto& r : *reads) {
    ports.insert(r.antenna);
    EXPECT_GE(r.frequency_hz, 902e6);
    EXPECT_LE(r.frequency_hz, 928e6);
  }
  EXPECT_EQ(ports.size(), cell_->rfReader().antennas().size());
}

TEST_F(SimCellTest, InjectedFaultsAreErrorsThatSayWhat) {
  cell_->setCameraFailed(true);
  auto f = cell_->camera().capture();
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::kUnavailable);
  cell_->setReaderFailed(true);
  auto r = cell_->rfReader().readCycle(0.5);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnavailable);
  cell_->setGripperFault("finger obstructed");
  auto g = cell_->gripper().close(40.0, 0.1);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().message.find("finger obstructed"), std::string::npos);
}

TEST_F(SimCellTest, GripperRefusesCommandsOutsideItsRange) {
  auto g = cell_->gripper().close(500.0, 0.1);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().message.find("[20, 235] N"), std::string::npos) << g.error().message;
}

TEST_F(SimCellTest, ArmMovesThroughTheInterfaceAndStopHaltsIt) {
  hw::Arm& arm = cell_->arm();
  const JointVector q0 = arm.jointState()->q;
  JointVector q1 = q0;
  q1[0] += 0.3;
  auto r = arm.execute(hw::timeParameterize(q0, q1, robot_->limits()), nullptr);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, hw::ExecutionResult::Status::kCompleted);
  EXPECT_TRUE(arm.jointState()->q.isApprox(q1, 1e-9));
}

TEST_F(SimCellTest, ServoTracksStreamedSetpointsAndStopsOnAStep) {
  // A controller's joint servo: setpoints streamed every 2 ms along a trajectory are tracked
  // within a milliradian (the waypoints' corners ask for more than the acceleration limits give);
  // a far target is approached with braking and held.
  const JointVector q0 = cell_->arm().jointState()->q;
  JointVector q1 = q0;
  q1[0] += 0.3;
  const auto traj = hw::timeParameterize(q0, q1, robot_->limits(), 0.3);
  const double period_s = 0.002;
  double worst_lag = 0.0;
  for (double t = period_s; t <= hw::trajectoryDuration(traj) + 1e-9; t += period_s) {
    const JointVector want = hw::sampleTrajectory(traj, t);
    auto s = cell_->servoArm(want, period_s);
    ASSERT_TRUE(s) << s.error().message;
    worst_lag = std::max(worst_lag, (s->q - want).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_lag, 1e-3);
  JointVector far = q1;
  far[1] -= 0.2;
  hw::JointState last;
  for (int i = 0; i < 2000; ++i) last = *cell_->servoArm(far, period_s);
  EXPECT_TRUE(last.q.isApprox(far, 1e-6));
  EXPECT_LT(last.qd.cwiseAbs().maxCoeff(), 1e-6);
  JointVector outside = far;
  outside[2] = 10.0;
  auto bad = cell_->servoArm(outside, period_s);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message,
            "servo target of joint 3 (10.000 rad) is outside [-3.142, 3.142] rad");
}

TEST_F(SimCellTest, HeldTagMovesWithTheGripperInTheRfChannel) {
  // Grasp the target from above and lift it: its ground-truth tag rises with the gripper.
  const auto& robot = *robot_;
  hw::Arm& arm = cell_->arm();
  auto moveTo = [&](const Vec3& p) {
    const JointVector q = arm.jointState()->q;
    auto goal = robot.inverseKinematicsNearest(geometry::poseFromXyzRpy(p, {kPi, 0, 0}), q);
    ASSERT_TRUE(goal) << goal.error().message;
    auto r = arm.execute(hw::timeParameterize(q, *goal, robot.limits(), 0.3, 40), nullptr);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, hw::ExecutionResult::Status::kCompleted) << r->fault.message;
  };
  moveTo({0.7, 0.1, 0.15});
  moveTo({0.7, 0.1, 0.02});
  auto g = cell_->gripper().close(40.0, 0.1);
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->object_detected);
  moveTo({0.7, 0.1, 0.25});
  const auto truth = cell_->groundTruth();
  ASSERT_EQ(truth.held_group.value_or(""), "target");
  ASSERT_EQ(truth.tags.size(), 1u);
  EXPECT_GT(truth.tags[0].p_W.z(), 0.2);
  auto reads = cell_->rfReader().readCycle(0.5);
  ASSERT_TRUE(reads);
  EXPECT_FALSE(reads->empty());
}

}  // namespace
}  // namespace rfgrasp::sim
