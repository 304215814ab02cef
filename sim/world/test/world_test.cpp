#include "sim/world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>

#include "core/geometry/top_down.hpp"
#include "core/hw/trajectory.hpp"
#include "core/robot/test/robot_test_support.hpp"

namespace rfgrasp::sim {
namespace {

using geometry::kPi;

using robot::test::cellHomeQ;

Object block(const std::string& name, const Vec3& size, const Vec3& center, double mass = 0.1) {
  Object o;
  o.name = name;
  o.shape = Box{size};
  o.T_W_O = geometry::poseFromXyzRpy(center, {0, 0, 0});
  o.mass_kg = mass;
  o.color = Rgb{0.2, 0.7, 0.2};
  return o;
}

// A top-down grasp pose: tcp z pointing down, fingers closing along world y.
Pose topDown(const Vec3& p) { return geometry::poseFromXyzRpy(p, {kPi, 0.0, 0.0}); }

class WorldTest : public ::testing::Test {
 protected:
  std::unique_ptr<World> make(Scene scene) {
    scene.name = "test";
    scene.initial_q = cellHomeQ();
    // A valid scene names a tagged target; tag the first object unless the test did.
    if (scene.targets.empty()) {
      if (scene.objects.empty()) {
        scene.objects.push_back(block("far", Vec3(0.04, 0.04, 0.04), {0.95, 0.5, 0.02}));
      }
      if (!scene.objects[0].tag) {
        scene.objects[0].tag = RfidTag{"3034257BF7194E4000000001", Vec3::Zero()};
      }
      scene.targets.push_back(scene.objects[0].name);
    }
    auto w = World::create(scene, robot_);
    EXPECT_TRUE(w) << (w ? "" : w.error().message);
    return w ? std::move(*w) : nullptr;
  }

  // A straight tcp line from the arm's pose to `target` (IK at each waypoint, near the last),
  // each waypoint timed for `velocity_fraction` of the velocity limits and at least `min_dt_s`.
  // Empty when a waypoint is out of reach.
  std::optional<hw::JointTrajectory> straightLine(const World& w, const Pose& target, int steps,
                                                  double velocity_fraction = 0.3,
                                                  double min_dt_s = 0.05) const {
    const Pose start = robot_.tcpPose(w.armState().q);
    hw::JointTrajectory traj;
    JointVector q = w.armState().q;
    traj.points.push_back({q, 0.0});
    double t = 0.0;
    for (int k = 1; k <= steps; ++k) {
      const Pose T = geometry::interpolatePose(start, target, static_cast<double>(k) / steps);
      auto next = robot_.inverseKinematicsNearest(T, q);
      EXPECT_TRUE(next) << (next ? "" : next.error().message);
      if (!next) return std::nullopt;
      t += hw::segmentDuration(q, *next, robot_.limits(), velocity_fraction, min_dt_s);
      traj.points.push_back({*next, t});
      q = *next;
    }
    return traj;
  }

  // Moves the tcp along a straight line to `target`.
  hw::ExecutionResult moveTo(World& w, const Pose& target, int steps = 10) {
    const auto traj = straightLine(w, target, steps);
    if (!traj) return {};
    auto r = w.followTrajectory(*traj, nullptr);
    EXPECT_TRUE(r) << (r ? "" : r.error().message);
    return r ? *r : hw::ExecutionResult{};
  }

  // Approach from 15 cm above, descend to `grasp_z` (tcp height), close, lift to 25 cm.
  GripperResult graspAt(World& w, const Vec3& p_xy, double grasp_z, bool* faulted = nullptr) {
    moveTo(w, topDown({p_xy.x(), p_xy.y(), grasp_z + 0.15}));
    const auto down = moveTo(w, topDown({p_xy.x(), p_xy.y(), grasp_z}));
    if (down.status == hw::ExecutionResult::Status::kFaulted) {
      if (faulted != nullptr) *faulted = true;
      return {};
    }
    GripperResult g = w.closeGripper(40.0, 0.1);
    moveTo(w, topDown({p_xy.x(), p_xy.y(), 0.25}));
    return g;
  }

  robot::RobotModel robot_ = robot::test::loadCellModel();
};

TEST_F(WorldTest, LoneBlockIsGraspedAndLifted) {
  Scene s;
  s.objects.push_back(block("block", Vec3(0.05, 0.05, 0.05), {0.6, 0.0, 0.025}));
  auto w = make(s);
  ASSERT_TRUE(w);
  const double z0 = w->objectPose("block")->translation().z();
  EXPECT_NEAR(z0, 0.025, 2e-3);
  const GripperResult g = graspAt(*w, {0.6, 0.0, 0}, 0.02);
  ASSERT_TRUE(g.held_group.has_value());
  EXPECT_EQ(*g.held_group, "block");
  EXPECT_TRUE(g.state.object_detected);
  EXPECT_NEAR(g.state.width_m, 0.05, 4e-3);
  EXPECT_GT(w->objectPose("block")->translation().z(), z0 + 0.15);
  // Opening drops it back onto the table.
  w->openGripper(0.1);
  EXPECT_FALSE(w->heldGroup().has_value());
  EXPECT_LT(w->objectPose("block")->translation().z(), 0.06);
}

TEST_F(WorldTest, BlockUnderAWidePlateIsNotGrasped) {
  Scene s;
  s.objects.push_back(block("block", Vec3(0.05, 0.05, 0.05), {0.6, 0.0, 0.025}));
  s.objects.push_back(block("plate", Vec3(0.11, 0.11, 0.03), {0.6, 0.0, 0.066}, 0.3));
  auto w = make(s);
  ASSERT_TRUE(w);
  bool faulted = false;
  const GripperResult g = graspAt(*w, {0.6, 0.0, 0}, 0.02, &faulted);
  EXPECT_FALSE(g.held_group.has_value() && *g.held_group == "block");
  EXPECT_LT(w->objectPose("block")->translation().z(), 0.05);
}

TEST_F(WorldTest, TooWideObjectIsNotGrasped) {
  Scene s;
  s.objects.push_back(block("crate", Vec3(0.11, 0.11, 0.08), {0.6, 0.0, 0.04}, 0.4));
  auto w = make(s);
  ASSERT_TRUE(w);
  bool faulted = false;
  const GripperResult g = graspAt(*w, {0.6, 0.0, 0}, 0.04, &faulted);
  EXPECT_FALSE(g.held_group.has_value());
  EXPECT_LT(w->objectPose("crate")->translation().z(), 0.06);
}

TEST_F(WorldTest, CoverIsLiftedBeforeWhatLiesUnderIt) {
  Scene s;
  s.objects.push_back(block("block", Vec3(0.04, 0.04, 0.04), {0.6, 0.0, 0.02}));
  Cover c;
  c.name = "sheet";
  c.center_x_m = 0.6;
  c.center_y_m = 0.0;
  c.size_x_m = 0.24;
  c.size_y_m = 0.24;
  s.covers.push_back(c);
  auto w = make(s);
  ASSERT_TRUE(w);
  const GripperResult g = graspAt(*w, {0.6, 0.0, 0}, 0.025);
  ASSERT_TRUE(g.held_group.has_value());
  EXPECT_EQ(*g.held_group, "sheet");
  // The block stays on the table, now uncovered.
  EXPECT_LT(w->objectPose("block")->translation().z(), 0.03);
  double lowest_tile = 1.0;
  for (const auto& b : w->bodies()) {
    if (b.group == "sheet") lowest_tile = std::min(lowest_tile, b.T_W_B.translation().z());
  }
  EXPECT_GT(lowest_tile, 0.08);
}

TEST_F(WorldTest, SettledPileIsStable) {
  Scene s;
  s.objects.push_back(block("a", Vec3(0.08, 0.08, 0.04), {0.6, 0.0, 0.02}, 0.3));
  s.objects.push_back(block("b", Vec3(0.06, 0.06, 0.04), {0.6, 0.0, 0.06}, 0.2));
  s.objects.push_back(block("c", Vec3(0.04, 0.04, 0.04), {0.61, 0.0, 0.10}, 0.1));
  auto w = make(s);
  ASSERT_TRUE(w);
  std::map<std::string, Vec3> before;
  for (const char* n : {"a", "b", "c"}) before[n] = w->objectPose(n)->translation();
  w->step(480);  // 2 s
  for (const char* n : {"a", "b", "c"}) {
    EXPECT_LT((w->objectPose(n)->translation() - before[n]).norm(), 1e-3) << n;
  }
  EXPECT_NEAR(before["c"].z(), 0.10, 3e-3);
}

TEST_F(WorldTest, DrivingIntoTheTableIsAProtectiveStop) {
  Scene s;
  auto w = make(s);
  ASSERT_TRUE(w);
  moveTo(*w, topDown({0.6, 0.0, 0.15}));
  const auto r = moveTo(*w, topDown({0.6, 0.0, -0.05}));
  EXPECT_EQ(r.status, hw::ExecutionResult::Status::kFaulted);
  EXPECT_EQ(r.fault.kind, hw::FaultKind::kProtectiveStop);
  EXPECT_NE(r.fault.message.find("table"), std::string::npos) << r.fault.message;
  EXPECT_TRUE(w->armFault().active());
  // A faulted arm refuses motion until the fault is cleared.
  const JointVector q = w->armState().q;
  auto refused = w->followTrajectory(hw::JointTrajectory{{{q, 0.0}, {q, 1.0}}}, nullptr);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
}

TEST_F(WorldTest, AStoppedArmMayWithdrawButNotPressFurther) {
  Scene s;
  auto w = make(s);
  ASSERT_TRUE(w);
  moveTo(*w, topDown({0.6, 0.0, 0.15}));
  ASSERT_EQ(moveTo(*w, topDown({0.6, 0.0, -0.05})).status, hw::ExecutionResult::Status::kFaulted);
  const double stopped_z = robot_.tcpPose(w->armState().q).translation().z();
  // Reset and keep pressing in: stopped again, barely deeper.
  w->clearArmFault();
  const auto deeper = moveTo(*w, topDown({0.6, 0.0, -0.05}));
  EXPECT_EQ(deeper.status, hw::ExecutionResult::Status::kFaulted);
  EXPECT_NEAR(robot_.tcpPose(w->armState().q).translation().z(), stopped_z, 2e-3);
  // Reset and back out the way it came: the arm leaves the contact without a new stop.
  w->clearArmFault();
  const auto out = moveTo(*w, topDown({0.6, 0.0, 0.15}));
  EXPECT_EQ(out.status, hw::ExecutionResult::Status::kCompleted) << out.fault.message;
  // Out of contact the allowance is gone: driving in again stops where it stopped first.
  const auto again = moveTo(*w, topDown({0.6, 0.0, -0.05}));
  EXPECT_EQ(again.status, hw::ExecutionResult::Status::kFaulted);
  EXPECT_NEAR(robot_.tcpPose(w->armState().q).translation().z(), stopped_z, 2e-3);
}

TEST_F(WorldTest, FingersStoppedOnTwoBodiesCloseOnOnceTheArmLiftsAwayFromOne) {
  // A block on a wider one, set off to one side: closing just under where they meet, one
  // finger stops on the lower block and the other on the upper one, so nothing is held yet.
  // As the arm lifts, the finger on the upper block loses it and closes on, as a gripper
  // under force does, onto the lower block: that one is held, and comes up with the upper one
  // on it.
  Scene s;
  s.objects.push_back(block("lower", Vec3(0.06, 0.06, 0.05), {0.6, 0.0, 0.025}));
  s.objects.push_back(block("upper", Vec3(0.06, 0.04, 0.04), {0.6, 0.015, 0.07}));
  auto w = make(s);
  ASSERT_TRUE(w);
  moveTo(*w, topDown({0.6, 0.0, 0.2}));
  ASSERT_EQ(moveTo(*w, topDown({0.6, 0.0, 0.045})).status, hw::ExecutionResult::Status::kCompleted);
  const GripperResult g = w->closeGripper(40.0, 0.1);
  EXPECT_FALSE(g.held_group.has_value());
  EXPECT_TRUE(g.state.object_detected);  // stopped on the blocks
  EXPECT_GT(g.state.width_m, 0.062);     // wider than the lower block: on the upper one too
  moveTo(*w, topDown({0.6, 0.0, 0.25}));
  ASSERT_TRUE(w->heldGroup().has_value());
  EXPECT_EQ(*w->heldGroup(), "lower");
  EXPECT_TRUE(w->gripperState().object_detected);
  EXPECT_NEAR(w->gripperState().width_m, 0.06, 4e-3);
  EXPECT_GT(w->objectPose("lower")->translation().z(), 0.15);
}

TEST_F(WorldTest, FingersClosedAcrossAFixedBinsCornerPinchIt) {
  // A fixed bin, 20 x 20 x 15 cm, at (0.6, 0): its +x and +y walls meet at (0.7, 0.1).
  Scene s;
  Occluder bin;
  bin.name = "bin";
  bin.kind = OccluderKind::kBin;
  bin.T_W_O = geometry::poseFromXyzRpy({0.6, 0.0, 0.0}, {0.0, 0.0, 0.0});
  bin.size_m = Vec3(0.2, 0.2, 0.15);
  bin.fixed = true;
  s.occluders.push_back(bin);
  auto w = make(s);
  ASSERT_TRUE(w);
  // The tcp 3 cm below the rim just inside the corner, the fingers closing along the corner's
  // diagonal (yaw + pi/2 = 135 degrees): one finger closes on the +x wall, one on the +y wall.
  const Vec3 p(0.69, 0.09, 0.12);
  const double yaw = kPi / 4;
  moveTo(*w, geometry::topDownPose(p + Vec3(0, 0, 0.1), yaw));
  ASSERT_EQ(moveTo(*w, geometry::topDownPose(p, yaw)).status,
            hw::ExecutionResult::Status::kCompleted);
  const GripperResult g = w->closeGripper(40.0, 0.1);
  EXPECT_FALSE(g.held_group.has_value());
  // The lift is a protective stop, as across one wall: the walls are one rigid bin.
  const auto up = moveTo(*w, geometry::topDownPose(p + Vec3(0, 0, 0.1), yaw));
  EXPECT_EQ(up.status, hw::ExecutionResult::Status::kFaulted);
  EXPECT_NE(up.fault.message.find("hold fixed"), std::string::npos) << up.fault.message;
  // Opened, the arm leaves.
  w->clearArmFault();
  w->openGripper(0.1);
  const auto out = moveTo(*w, geometry::topDownPose(p + Vec3(0, 0, 0.1), yaw));
  EXPECT_EQ(out.status, hw::ExecutionResult::Status::kCompleted) << out.fault.message;
}

TEST_F(WorldTest, TrajectoriesOutsideLimitsAreRefusedWithoutMotion) {
  Scene s;
  auto w = make(s);
  ASSERT_TRUE(w);
  const JointVector q0 = w->armState().q;
  JointVector q1 = q0;
  q1[0] += 1.0;
  auto r = w->followTrajectory(hw::JointTrajectory{{{q0, 0.0}, {q1, 0.05}}}, nullptr);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("rad/s"), std::string::npos);
  EXPECT_TRUE(w->armState().q.isApprox(q0));
}

TEST_F(WorldTest, ArmRespectsAccelerationLimits) {
  Scene s;
  auto w = make(s);
  ASSERT_TRUE(w);
  const JointVector q0 = w->armState().q;
  JointVector q1 = q0;
  q1[0] += 0.5;
  // A step in velocity at the limit: the arm must ramp up at <= a_max.
  const double t = 0.5 / robot_.limits().velocity_rad_s[0];
  const double t0 = w->time_s();
  auto r = w->followTrajectory(hw::JointTrajectory{{{q0, 0.0}, {q1, t}}}, nullptr);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, hw::ExecutionResult::Status::kCompleted);
  EXPECT_TRUE(w->armState().q.isApprox(q1, 1e-9));
  // With a = 8 rad/s^2 and v = pi rad/s the move takes longer than the reference.
  EXPECT_GT(w->time_s() - t0, t + 0.9 * robot_.limits().velocity_rad_s[0] / 8.0);
}

// A straight tcp move timed for the velocity limits only (as the engine's moveLinear times it)
// asks the joints for more acceleration than they have at its start. The arm must still keep
// to the line, slowing the whole path rather than letting each joint lag on its own: with a
// fixed wall 4 cm under the middle of the line, lagging joints dropped the tcp into it.
TEST_F(WorldTest, AStraightMoveKeepsToItsLineWhenTheJointsCannotKeepUp) {
  const Vec3 a(0.721, -0.365, 0.30), b(0.408, -0.409, 0.30);
  Scene s;
  Occluder block;
  block.name = "block";
  block.kind = OccluderKind::kWall;
  block.size_m = Vec3(0.12, 0.05, 0.30 - 0.04);  // a wall along x, across the line's middle
  const Vec3 mid = 0.5 * (a + b);
  block.T_W_O = geometry::poseFromXyzRpy({mid.x(), mid.y(), 0.0}, {0, 0, 0});
  s.occluders.push_back(block);
  auto w = make(s);
  ASSERT_TRUE(w);
  ASSERT_EQ(moveTo(*w, topDown(a), 20).status, hw::ExecutionResult::Status::kCompleted);
  ASSERT_EQ(moveTo(*w, geometry::poseFromXyzRpy(a, {kPi, 0.0, 1.374}), 20).status,
            hw::ExecutionResult::Status::kCompleted);
  // Timed as the engine's moveLinear times it: half the velocity limits, 0.04 s at least.
  const auto traj = straightLine(*w, topDown(b), 24, 0.5, 0.04);
  ASSERT_TRUE(traj);
  const JointVector q = traj->points.back().q;
  const double t = traj->points.back().time_from_start_s;
  const double t0 = w->time_s();
  auto r = w->followTrajectory(*traj, nullptr);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, hw::ExecutionResult::Status::kCompleted) << r->fault.message;
  EXPECT_TRUE(w->armState().q.isApprox(q, 1e-6));
  EXPECT_GE(w->time_s() - t0, t - 1e-9);  // slower than the reference where it had to be
}

// The arm is simulated as its URDF shapes, not as the planners' sphere covers of them: the
// gripper body (a 9 cm box) slides down past a fixed wall 6 mm from its face, which its sphere
// cover (13 mm past that face) would meet, and stops on one 3 mm inside that face.
TEST_F(WorldTest, TheGripperBodyIsItsBoxNotItsSphereCover) {
  const auto& shapes = robot_.collisionShapes();
  const auto body = std::find_if(shapes.begin(), shapes.end(),
                                 [](const auto& c) { return c.link == "gripper_base"; });
  ASSERT_NE(body, shapes.end());
  ASSERT_EQ(body->kind, robot::CollisionShape::Kind::kBox);
  const double half_x = 0.5 * body->size_m.x();
  double bulge = 0.0;  // how far the sphere cover reaches past the box's +x face
  const Pose T_W_E = robot_.tcpPose(cellHomeQ());
  for (const auto& sp : robot_.placedSpheres(cellHomeQ())) {
    if (sp.link != "gripper_base") continue;
    const Vec3 p_E = T_W_E.inverse() * sp.center_W;
    bulge = std::max(bulge, std::abs(p_E.x()) + sp.radius_m - half_x);
  }
  ASSERT_GT(bulge, 0.01);
  for (const double gap : {0.006, -0.003}) {
    Scene s;
    Occluder wall;
    wall.name = "wall";
    wall.kind = OccluderKind::kWall;
    wall.fixed = true;
    // Along y, beside the body's +x face; below the flange at the lowest tcp (0.08 + 0.155).
    // (A wall's size: length, thickness, height; turned a quarter about z to run along y.)
    wall.size_m = Vec3(0.2, 0.02, 0.22);
    wall.T_W_O = geometry::poseFromXyzRpy({0.6 + half_x + gap + 0.01, 0.0, 0.0}, {0, 0, kPi / 2});
    s.occluders.push_back(wall);
    auto w = make(s);
    ASSERT_TRUE(w);
    ASSERT_EQ(moveTo(*w, topDown({0.6, 0.0, 0.30}), 20).status,
              hw::ExecutionResult::Status::kCompleted);
    const auto r = moveTo(*w, topDown({0.6, 0.0, 0.08}), 20);
    if (gap > 0.0) {
      EXPECT_EQ(r.status, hw::ExecutionResult::Status::kCompleted) << r.fault.message;
    } else {
      EXPECT_EQ(r.status, hw::ExecutionResult::Status::kFaulted);
      EXPECT_NE(r.fault.message.find("gripper_base"), std::string::npos) << r.fault.message;
    }
  }
}

TEST_F(WorldTest, DeterministicForTheSameScene) {
  Scene s;
  s.objects.push_back(block("a", Vec3(0.05, 0.05, 0.05), {0.6, 0.0, 0.03}));
  s.objects.push_back(block("b", Vec3(0.04, 0.04, 0.04), {0.6, 0.12, 0.09}));  // dropped
  auto w1 = make(s);
  auto w2 = make(s);
  ASSERT_TRUE(w1 && w2);
  ASSERT_EQ(graspAt(*w1, {0.6, 0.0, 0}, 0.02).held_group.value_or(""), "a");
  ASSERT_EQ(graspAt(*w2, {0.6, 0.0, 0}, 0.02).held_group.value_or(""), "a");
  w1->openGripper(0.1);
  w2->openGripper(0.1);
  for (const char* n : {"a", "b"}) {
    EXPECT_TRUE(w1->objectPose(n)->isApprox(*w2->objectPose(n), 1e-12)) << n;
  }
}

TEST_F(WorldTest, TagsFollowTheirObjects) {
  Scene s;
  Object o = block("tagged", Vec3(0.05, 0.05, 0.05), {0.6, 0.0, 0.025});
  o.tag = RfidTag{"3034257BF7194E4000001A85", Vec3(0, 0, 0.025)};
  s.objects.push_back(o);
  s.targets.push_back("tagged");
  auto w = make(s);
  ASSERT_TRUE(w);
  ASSERT_EQ(w->tags().size(), 1u);
  EXPECT_NEAR(w->tags()[0].p_W.z(), 0.05, 2e-3);
  graspAt(*w, {0.6, 0.0, 0}, 0.02);
  EXPECT_GT(w->tags()[0].p_W.z(), 0.2);
}

}  // namespace
}  // namespace rfgrasp::sim
