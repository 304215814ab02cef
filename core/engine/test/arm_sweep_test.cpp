// The whole-arm check of a planner's path against the map, with boxes placed where the arm's
// links are (exact answers from the robot model itself).
#include "core/engine/arm_sweep.hpp"

#include <gtest/gtest.h>

#include "core/robot/test/robot_test_support.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::engine {
namespace {

using geometry::Vec3;

// The sphere farthest from the base's axis at q (the shoulder's pan moves it farthest, so no
// other link's sphere comes near where it is at nearby pans).
robot::PlacedSphere outermost(const robot::RobotModel& robot, const JointVector& q) {
  robot::PlacedSphere best;
  double r = -1.0;
  for (const auto& s : robot.placedSpheres(q)) {
    if (s.center_W.head<2>().norm() > r) r = s.center_W.head<2>().norm(), best = s;
  }
  return best;
}

// A 2 cm cube at p: the map's only solid (the table lies below the box checked).
plugin::testing::BoxClearance cubeAt(const Vec3& p) {
  plugin::testing::BoxWorld w;
  w.table_height_m = -1.0;
  w.boxes.push_back({p - Vec3::Constant(0.01), p + Vec3::Constant(0.01)});
  return plugin::testing::BoxClearance(w);
}

const geometry::Aabb kBox{{0.0, -1.0, -0.2}, {1.2, 1.0, 1.0}};

TEST(ArmSweepTest, APathIsKeptUpToTheWaypointWhoseWayMeetsSomething) {
  const robot::RobotModel robot = robot::test::loadCellModel();
  JointVector q0;
  q0 << 2.5, -1.95, 1.65, -1.72, -1.5708, 1.5708;  // reaching out over the table
  std::vector<JointVector> path;
  for (int i = 1; i <= 4; ++i) {
    JointVector q = q0;
    q[0] += 0.3 * i;  // the shoulder pans the whole arm round, 0.3 rad per waypoint
    path.push_back(q);
  }
  // Nothing in the way: all of it.
  const auto far = cubeAt({0.6, -0.8, 0.05});
  EXPECT_EQ(clearPrefix(robot, q0, path, far, kBox), 4u);
  // A cube where the outermost link is at the third waypoint: the first two are kept.
  const robot::PlacedSphere fore = outermost(robot, path[2]);
  ASSERT_TRUE(kBox.contains(fore.center_W));
  std::string hit;
  EXPECT_EQ(clearPrefix(robot, q0, path, cubeAt(fore.center_W), kBox, &hit), 2u);
  EXPECT_EQ(hit, fore.link);
  // A cube where that link passes halfway between the first two waypoints, clear of both:
  // the sweep between them finds it, and nothing is kept.
  JointVector mid = q0;
  mid[0] += 0.45;
  const auto in_between = cubeAt(outermost(robot, mid).center_W);
  for (const JointVector& q : {path[0], path[1]}) {
    for (const auto& sp : robot.placedSpheres(q)) {
      ASSERT_GE(in_between.distance(sp.center_W, nullptr), sp.radius_m) << "clear at the ends";
    }
  }
  EXPECT_EQ(clearPrefix(robot, path[0], {path[1]}, in_between, kBox), 0u);
  // Outside the map's box nothing is checked.
  const geometry::Aabb elsewhere{{2.0, 2.0, 2.0}, {3.0, 3.0, 3.0}};
  EXPECT_EQ(clearPrefix(robot, q0, path, cubeAt(fore.center_W), elsewhere), 4u);
}

}  // namespace
}  // namespace rfgrasp::engine
