// The engine's way over the top (crossWay), over elevation memories with exact walls, with the
// cell's own robot model deciding what is within reach.
#include "core/engine/crossing.hpp"

#include <gtest/gtest.h>

#include "core/geometry/top_down.hpp"
#include "core/robot/test/robot_test_support.hpp"
#include "core/vision/test/top_down_scene.hpp"

namespace rfgrasp::engine {
namespace {

using geometry::Vec3;

class CrossingTest : public ::testing::Test {
 protected:
  CrossingTest() : memory_(makeMemory()) {
    // The whole table seen bare: cells known at 0 m.
    memory_.markOccupied(Vec3(0.65, 0.0, 0.0), 1.0, 0.0f);
  }

  static mapping::ElevationMemory makeMemory() {
    vision::HeightmapSpec grid;
    grid.origin_W = Vec3(0.25, -0.6, 0.0);
    grid.resolution_m = 0.01;
    grid.width_px = 80;
    grid.height_px = 120;
    return *mapping::ElevationMemory::create(grid);
  }

  // A wall `height_m` tall along x at y, from x0 to x1, 1 cm thick.
  void wallAlongX(double y, double x0, double x1, float height_m) {
    for (double x = x0; x <= x1 + 1e-9; x += 0.005) {
      memory_.markOccupied(Vec3(x, y, 0.0), 0.006, height_m);
    }
  }

  JointVector seedAt(const Vec3& p, double yaw) const {
    auto q = robot_.inverseKinematicsNearest(geometry::topDownPose(p, yaw), home_);
    EXPECT_TRUE(q.has_value());
    return q.value_or(home_);
  }

  robot::RobotModel robot_ = robot::test::loadCellModel();
  const JointVector home_ = (JointVector() << 3.14159, -1.2, 1.0, -1.37, -1.57, 0.0).finished();
  mapping::ElevationMemory memory_;
  CrossingSpec spec_;
};

TEST_F(CrossingTest, AWallOnTheWayIsCrossedAboveItsTopAndTheRestAtTheCarryHeight) {
  wallAlongX(0.0, 0.4, 0.7, 0.26f);
  const Vec3 from(0.55, -0.3, 0.2), to(0.55, 0.3, 0.2);
  const Crossing way = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.5, seedAt(from, 0.0));
  ASSERT_TRUE(way.ok);
  EXPECT_NEAR((way.poses.front().translation() - Vec3(from.x(), from.y(), 0.0)).head<2>().norm(),
              0.0, 1e-9);
  EXPECT_NEAR((way.poses.back().translation() - Vec3(to.x(), to.y(), 0.0)).head<2>().norm(), 0.0,
              1e-9);
  EXPECT_NEAR(geometry::yawOf(way.poses.back()), 0.5, 1e-9);
  bool over_the_wall = false;
  for (const auto& T : way.poses) {
    const Vec3 p = T.translation();
    // Every point is as high as the carry height (the wall asks for less): within reach here.
    EXPECT_NEAR(p.z(), spec_.carry_height_m, 1e-9) << p.transpose();
    if (std::abs(p.y()) < 0.03) over_the_wall = true;
  }
  EXPECT_TRUE(over_the_wall);

  // A carry height below the wall's top: the points by the wall rise to clear it, the others
  // keep to the carry height.
  spec_.carry_height_m = 0.15;
  const Crossing low = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.5, seedAt(from, 0.0));
  ASSERT_TRUE(low.ok);
  for (const auto& T : low.poses) {
    const Vec3 p = T.translation();
    const bool near_wall = std::abs(p.y()) <= spec_.step_m + spec_.radius_m + 0.01;
    if (near_wall) {
      EXPECT_GE(p.z(), 0.26 + spec_.clearance_m - 1e-6) << p.transpose();
    } else if (std::abs(p.y()) > spec_.step_m + spec_.radius_m + 0.02) {
      EXPECT_NEAR(p.z(), std::max({0.15, from.z(), to.z()}), 1e-9) << p.transpose();
    }
  }
}

TEST_F(CrossingTest, TheWayStartsFromWhereTheToolIsThoughItLooksAskew) {
  // After an exploration view the camera looks askew: the tool leans 0.8 rad off straight down.
  // Upright there the wrist is turned far from where it is, so the way's first line runs from
  // the tool's pose as it is, not from upright at `from`.
  const Vec3 from(0.5, -0.2, 0.35), to(0.5, 0.25, 0.3);
  geometry::Pose view = geometry::topDownPose(from, 0.0);
  view.linear() = Eigen::AngleAxisd(0.8, Vec3::UnitX()).toRotationMatrix() * view.linear();
  auto q = robot_.inverseKinematicsNearest(view, home_);
  ASSERT_TRUE(q.has_value());
  ASSERT_NEAR((robot_.tcpPose(*q).translation() - from).norm(), 0.0, 1e-6);
  const Crossing way = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.0, *q);
  ASSERT_TRUE(way.ok);
  EXPECT_NEAR((way.poses.front().translation() - from).head<2>().norm(), 0.0, 1e-9);
  EXPECT_NEAR(geometry::rotationDistance(way.poses.front().linear(),
                                         geometry::topDownPose(from, 0.0).linear()),
              0.0, 1e-9);
}

TEST_F(CrossingTest, AtTheEdgeOfReachTheWayStartsLowerAndRisesTowardTheBase) {
  // Far out over the table the arm does not reach the carry height; nearer the base it does.
  const Vec3 from(0.80, -0.38, 0.12), to(0.45, 0.0, 0.3);
  const JointVector q = seedAt(from, 0.0);
  ASSERT_FALSE(robot_.inverseKinematicsNearest(
      geometry::topDownPose(Vec3(from.x(), from.y(), spec_.carry_height_m), 0.0), q));
  const Crossing way = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.0, q);
  ASSERT_TRUE(way.ok);
  const double z0 = way.poses.front().translation().z();
  EXPECT_GE(z0, from.z());
  EXPECT_LT(z0, spec_.carry_height_m);
  // As high as the arm reaches there (to the search's 2 cm).
  EXPECT_FALSE(robot_.inverseKinematicsNearest(
      geometry::topDownPose(Vec3(from.x(), from.y(), z0 + 0.021), 0.0), q));
  EXPECT_NEAR(way.poses.back().translation().z(), spec_.carry_height_m, 1e-9);
  for (std::size_t i = 1; i < way.poses.size(); ++i) {
    EXPECT_GE(way.poses[i].translation().z(), way.poses[i - 1].translation().z() - 1e-9);
  }
}

TEST_F(CrossingTest, FarOutTheToolLeansTowardTheBaseWhereUprightItDoesNotReachOverAWall) {
  // An item held beside a 0.28 m wall 0.8 m out from the base: upright, the tcp does not reach
  // the wall's top plus the hang and the clearance there.
  wallAlongX(-0.30, 0.62, 0.80, 0.28f);
  const Vec3 from(0.72, -0.36, 0.12), to(0.45, 0.0, 0.3);
  spec_.hang_m = 0.05;
  const JointVector q = seedAt(from, 0.0);
  const double upright_need = 0.28 + spec_.hang_m + spec_.clearance_m;
  ASSERT_FALSE(robot_.inverseKinematicsNearest(
      geometry::topDownPose(Vec3(from.x(), from.y(), upright_need), 0.0), q));

  CrossingSpec upright = spec_;
  upright.tilts_rad = {0.0};
  const Crossing refused = crossWay(robot_, memory_, upright, from, 0.0, to, 0.0, q);
  ASSERT_FALSE(refused.ok);
  EXPECT_NEAR((refused.short_at - Vec3(from.x(), from.y(), 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(refused.short_need_m, upright_need, 1e-6);

  const Crossing way = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.0, q);
  ASSERT_TRUE(way.ok);
  const geometry::Pose& first = way.poses.front();
  // The first lean that reaches: 0.2 rad off the vertical, its top (the flange) nearer the base
  // than the tcp, and high enough for the lower edge it brings.
  const Vec3 down = first.linear().col(2);
  EXPECT_NEAR(std::acos(-down.z()), spec_.tilts_rad[1], 1e-6);
  const Vec3 flange = first * Vec3(0.0, 0.0, -0.2);
  EXPECT_LT(flange.head<2>().norm(), first.translation().head<2>().norm() - 0.03);
  EXPECT_GE(first.translation().z(),
            upright_need + spec_.radius_m * std::sin(spec_.tilts_rad[1]) - 1e-6);
  // Nearer the base the arm reaches upright again, and the way ends upright above `to`.
  const Vec3 last_down = way.poses.back().linear().col(2);
  EXPECT_NEAR(last_down.z(), -1.0, 1e-9);
  EXPECT_NEAR(geometry::yawOf(way.poses.back()), 0.0, 1e-9);
}

TEST_F(CrossingTest, WhatIsHeldHangsClearOfTheWallAndTooTallAWallIsReported) {
  wallAlongX(0.0, 0.4, 0.7, 0.26f);
  const Vec3 from(0.55, -0.3, 0.3), to(0.55, 0.3, 0.3);
  spec_.carry_height_m = 0.15;
  spec_.hang_m = 0.08;
  const Crossing way = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.0, seedAt(from, 0.0));
  ASSERT_TRUE(way.ok);
  for (const auto& T : way.poses) {
    const Vec3 p = T.translation();
    if (std::abs(p.y()) <= spec_.step_m + spec_.radius_m + 0.01) {
      EXPECT_GE(p.z(), 0.26 + spec_.hang_m + spec_.clearance_m - 1e-6) << p.transpose();
    }
  }

  // A wall no tcp height within reach clears: not ok, and where it stands is said.
  wallAlongX(0.0, 0.4, 0.7, 0.9f);
  const Crossing blocked = crossWay(robot_, memory_, spec_, from, 0.0, to, 0.0, seedAt(from, 0.0));
  EXPECT_FALSE(blocked.ok);
  EXPECT_LT(std::abs(blocked.short_at.y()), spec_.step_m + spec_.radius_m + 0.01);
  EXPECT_NEAR(blocked.short_height_m, 0.9, 1e-6);
  EXPECT_NEAR(blocked.short_need_m, 0.9 + spec_.hang_m + spec_.clearance_m, 1e-6);
  // This memory's cells are all markOccupied's guesses, which count as not known for sure.
  EXPECT_TRUE(blocked.short_unknown);
}

TEST_F(CrossingTest, ATurnIntoALeanIsClearUnlessWhatStandsUnderALinkReachesIt) {
  const auto elbow = robot::RobotModel::ElbowSide::kPositive;
  const Vec3 tcp(0.55, 0.0, 0.2);
  const double yaw = 0.0;
  const geometry::Pose leaned = geometry::graspPose(tcp, yaw, {0.0, 0.5});
  const JointVector q0 = seedAt(tcp, yaw);
  // The bare table: the turn clears, and standing upright too.
  EXPECT_TRUE(turnClears(robot_, memory_, 0.0, leaned, yaw, q0, elbow, 6, 0.01));
  // The camera's lowest point once leaned (its far end, tipped down), and a post under it.
  auto q = robot_.inverseKinematicsNearest(leaned, q0, elbow);
  ASSERT_TRUE(q.has_value());
  robot::PlacedSphere low;
  double low_z = 1e9;
  for (const auto& sp : robot_.placedSpheres(*q)) {
    if (sp.link == "camera_link" && sp.center_W.z() - sp.radius_m < low_z) {
      low_z = sp.center_W.z() - sp.radius_m;
      low = sp;
    }
  }
  ASSERT_LT(low_z, 1.0);
  const Vec3 post(low.center_W.x(), low.center_W.y(), 0.0);
  // How high a post there may stand under the arm at joint state q: under the lowest sphere,
  // grown by the 1 cm margin, whose disc reaches it (and the 1 cm cell it marks).
  const auto room = [&](const JointVector& at) {
    double z = 1e9;
    for (const auto& sp : robot_.placedSpheres(at)) {
      if (sp.link == "base_link" || sp.link == "shoulder_link") continue;
      const double r = sp.radius_m + 0.01;
      if ((sp.center_W - post).head<2>().norm() <= r + 0.015) z = std::min(z, sp.center_W.z() - r);
    }
    return z;
  };
  const double leaned_room = room(*q);
  auto upright_q = robot_.inverseKinematicsNearest(geometry::topDownPose(tcp, yaw), q0, elbow);
  ASSERT_TRUE(upright_q.has_value());
  // Upright, the camera stands higher there: the turn is what brings it down.
  ASSERT_GT(room(*upright_q), leaned_room + 0.02);
  // 3 cm short of what the leaned arm leaves: clear.
  memory_.markOccupied(post, 0.01, static_cast<float>(leaned_room - 0.03));
  EXPECT_TRUE(turnClears(robot_, memory_, 0.0, leaned, yaw, q0, elbow, 6, 0.01));
  // 1 cm into it: the turn meets the post; standing upright there does not.
  memory_.markOccupied(post, 0.01, static_cast<float>(leaned_room + 0.01));
  EXPECT_FALSE(turnClears(robot_, memory_, 0.0, leaned, yaw, q0, elbow, 6, 0.01));
  EXPECT_TRUE(
      turnClears(robot_, memory_, 0.0, geometry::topDownPose(tcp, yaw), yaw, q0, elbow, 6, 0.01));
}

TEST_F(CrossingTest, AnArmStandsClearUnlessWhatWasSeenUnderItReachesItsSpheres) {
  const Vec3 tcp(0.6, 0.1, 0.25);
  const JointVector q = seedAt(tcp, 0.0);
  EXPECT_TRUE(armClears(robot_, memory_, 0.0, q, 0.02, true));
  // A rim under the gripper: 6 cm below the tcp clears with a 2 cm margin, 1 cm below does not
  // (the fingertips' spheres reach about the tcp).
  memory_.markOccupied(Vec3(tcp.x(), tcp.y(), 0.0), 0.06, static_cast<float>(tcp.z() - 0.06));
  EXPECT_TRUE(armClears(robot_, memory_, 0.0, q, 0.02, false));
  memory_.markOccupied(Vec3(tcp.x(), tcp.y(), 0.0), 0.06, static_cast<float>(tcp.z() - 0.01));
  EXPECT_FALSE(armClears(robot_, memory_, 0.0, q, 0.02, false));
  // Never seen there, with a taller box seen elsewhere: clear unless the unseen counts as tall.
  mapping::ElevationMemory unseen = makeMemory();
  vision::testing::BoxScene tall;
  tall.min = Vec3(0.9, -0.5, 0.0);
  tall.max = Vec3(0.95, -0.45, 0.3);
  ASSERT_TRUE(unseen.observe(vision::testing::renderTopDown(tall, Vec3(0.92, -0.47, 0.6))));
  ASSERT_NEAR(unseen.maxHeight(), 0.3, 1e-5);
  EXPECT_TRUE(armClears(robot_, unseen, 0.0, q, 0.02, false));
  EXPECT_FALSE(armClears(robot_, unseen, 0.0, q, 0.02, true));
}

TEST_F(CrossingTest, ExplorationStartsWhereTheCameraLooksDownAtTheWorkspace) {
  const geometry::Aabb workspace{{0.25, -0.6, 0.0}, {1.05, 0.6, 0.4}};
  // Home, and the simulated scenes' initial pose (the camera looking at the table from its
  // near edge), both on home's branch.
  EXPECT_TRUE(looksAtWorkspace(robot_, home_, home_, workspace, 0.0));
  const JointVector initial =
      (JointVector() << 3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708).finished();
  EXPECT_TRUE(looksAtWorkspace(robot_, initial, home_, workspace, 0.0));
  // The camera turned up to the horizontal by the first wrist joint.
  JointVector level = home_;
  level[3] += geometry::kPi / 2;
  EXPECT_FALSE(looksAtWorkspace(robot_, level, home_, workspace, 0.0));
  // Looking down, but at the floor beside the table: the arm turned away by its base.
  JointVector away = home_;
  away[0] += geometry::kPi / 2;
  EXPECT_FALSE(looksAtWorkspace(robot_, away, home_, workspace, 0.0));
  // The same tcp pose on the other wrist branch.
  const auto solutions = robot_.inverseKinematics(robot_.tcpPose(home_));
  ASSERT_TRUE(solutions.has_value());
  int other_branches = 0;
  for (const JointVector& q : *solutions) {
    if ((q[4] < 0.0) == (home_[4] < 0.0) && (q[2] < 0.0) == (home_[2] < 0.0)) continue;
    ++other_branches;
    EXPECT_FALSE(looksAtWorkspace(robot_, q, home_, workspace, 0.0)) << q.transpose();
  }
  EXPECT_GT(other_branches, 0);
}

}  // namespace
}  // namespace rfgrasp::engine
