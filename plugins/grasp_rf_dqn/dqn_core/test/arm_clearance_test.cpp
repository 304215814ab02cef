#include "plugins/grasp_rf_dqn/dqn_core/arm_clearance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/top_down.hpp"
#include "plugins/grasp_rf_dqn/dqn_core/dqn_policy.hpp"

namespace rfgrasp::dqn {
namespace {

using geometry::Vec3;

// A flat table heightmap, 0.6 x 0.6 m at 2 mm, its corner at (0.3, -0.3).
vision::Heightmaps flatMaps() {
  vision::Heightmaps m;
  m.origin_W = Vec3(0.3, -0.3, 0.0);
  m.width_px = m.height_px = 300;
  m.height_m.assign(300 * 300, 0.0f);
  m.rgb.assign(3 * 300 * 300, 100);
  m.known.assign(300 * 300, 1);
  return m;
}

// Raises every cell whose centre lies within `half` (x, y) of `c` to `h`.
void raise(vision::Heightmaps& m, const Vec3& c, double half_x, double half_y, float h) {
  for (int r = 0; r < m.height_px; ++r) {
    for (int col = 0; col < m.width_px; ++col) {
      const Vec3 p = m.pixelCenter_W(r, col) - c;
      if (std::abs(p.x()) <= half_x && std::abs(p.y()) <= half_y) m.height_m[m.index(r, col)] = h;
    }
  }
}

const robot::RobotModel& cellRobot() {
  static const robot::RobotModel model = [] {
    auto m = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                         "/configs/robots/ur5e_cell.urdf");
    if (!m) throw std::runtime_error(m.error().message);
    return std::move(*m);
  }();
  return model;
}

TEST(SphereHitsHeightmap, ExactAnswersBelowAndBeside) {
  vision::Heightmaps m = flatMaps();
  // A sphere of 3 cm radius, its centre 10 cm above the table over a cell's centre.
  const Vec3 c = m.pixelCenter_W(150, 150) + Vec3(0, 0, 0.10);
  EXPECT_FALSE(sphereHitsHeightmap(m, c, 0.03));
  m.height_m[m.index(150, 150)] = 0.0695f;  // 0.5 mm below the sphere's lowest point
  EXPECT_FALSE(sphereHitsHeightmap(m, c, 0.03));
  m.height_m[m.index(150, 150)] = 0.0705f;
  EXPECT_TRUE(sphereHitsHeightmap(m, c, 0.03));
  // Beside it: a cell whose nearest point is 2.1 cm off (10 cells and a half), where the
  // sphere's underside is at 0.10 - sqrt(0.03^2 - 0.021^2) = 0.0786 m.
  m = flatMaps();
  m.height_m[m.index(150, 161)] = 0.0780f;
  EXPECT_FALSE(sphereHitsHeightmap(m, c, 0.03));
  m.height_m[m.index(150, 161)] = 0.0792f;
  EXPECT_TRUE(sphereHitsHeightmap(m, c, 0.03));
  // Beyond the radius nothing counts, however tall.
  m = flatMaps();
  m.height_m[m.index(150, 166)] = 1.0f;
  EXPECT_FALSE(sphereHitsHeightmap(m, c, 0.03));
}

TEST(SphereHitsHeightmap, CellsOutsideTheMapAreTable) {
  const vision::Heightmaps m = flatMaps();
  EXPECT_FALSE(sphereHitsHeightmap(m, Vec3(0.0, 0.0, 0.01), 0.05));
}

TEST(ArmClearance, OpenTableClears) {
  const vision::Heightmaps m = flatMaps();
  const ArmClearance arm(cellRobot(), m);
  plugin::GraspDecision d;
  d.p_W = Vec3(0.6, 0.0, 0.02);
  EXPECT_TRUE(arm.check(d)) << arm.check(d).error().message;
}

// Where the wrist's first link is, with the tcp at a top-down grasp at p (yaw 0) on the
// check's IK branch: one of the robot's spheres.
Vec3 wristAtGrasp(const Vec3& p, const ArmCheckOptions& opt) {
  auto q = cellRobot().inverseKinematicsNearest(geometry::topDownPose(p, 0.0), opt.seed_q);
  EXPECT_TRUE(q);
  Vec3 wrist = Vec3::Zero();
  for (const robot::PlacedSphere& s : cellRobot().placedSpheres(q.value_or(opt.seed_q))) {
    if (s.link == "wrist_1_link") wrist = s.center_W;
  }
  return wrist;
}

TEST(ArmClearance, AWallUnderTheWristIsFoundAndNamed) {
  plugin::GraspDecision d;
  d.p_W = Vec3(0.6, 0.0, 0.02);
  ArmCheckOptions opt;
  const Vec3 wrist = wristAtGrasp(d.p_W, opt);
  ASSERT_GT(wrist.z(), 0.1);
  const double off = std::hypot(wrist.x() - d.p_W.x(), wrist.y() - d.p_W.y());
  ASSERT_GT(off, 0.06) << "the wrist hangs to one side of the tool";
  // A 1 cm wall as tall as the wrist's centre, under it: the gripper clears it (it is 6 cm or
  // more from the tcp), the wrist does not.
  vision::Heightmaps m = flatMaps();
  raise(m, Vec3(wrist.x(), wrist.y(), 0), 0.005, 0.005, static_cast<float>(wrist.z()));
  const ArmClearance arm(cellRobot(), m, opt);
  auto r = arm.check(d);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(r.error().message.find("wrist_1_link"), std::string::npos) << r.error().message;
  // The same wall mirrored to the tool's other side, away from every link, clears.
  vision::Heightmaps mirrored = flatMaps();
  raise(mirrored, Vec3(2 * d.p_W.x() - wrist.x(), 2 * d.p_W.y() - wrist.y(), 0), 0.005, 0.005,
        static_cast<float>(wrist.z()));
  const ArmClearance arm2(cellRobot(), mirrored, opt);
  EXPECT_TRUE(arm2.check(d)) << arm2.check(d).error().message;
}

TEST(ArmClearance, AWallOutOfTheLatestViewsIsTakenFromTheSurroundings) {
  plugin::GraspDecision d;
  d.p_W = Vec3(0.6, 0.0, 0.02);
  ArmCheckOptions opt;
  const Vec3 wrist = wristAtGrasp(d.p_W, opt);
  ASSERT_GT(wrist.z(), 0.1);
  // The latest views did not see around the wrist (filled as table); a frame earlier in the
  // task saw a wall there as tall as the wrist's centre, on the task's 1 cm grid.
  vision::Heightmaps m = flatMaps();
  for (int r = 0; r < m.height_px; ++r) {
    for (int c = 0; c < m.width_px; ++c) {
      const Vec3 p = m.pixelCenter_W(r, c) - wrist;
      if (std::abs(p.x()) < 0.03 && std::abs(p.y()) < 0.03) m.known[m.index(r, c)] = 0;
    }
  }
  vision::Heightmaps seen;
  seen.origin_W = Vec3(0.25, -0.6, 0.0);
  seen.resolution_m = 0.01;
  seen.width_px = 80;
  seen.height_px = 120;
  seen.height_m.assign(80 * 120, 0.0f);
  seen.known.assign(80 * 120, 1);
  const int wc = static_cast<int>(std::floor((wrist.x() - 0.25) / 0.01));
  const int wr = static_cast<int>(std::floor((wrist.y() + 0.6) / 0.01));
  seen.height_m[seen.index(wr, wc)] = static_cast<float>(wrist.z());
  EXPECT_TRUE(ArmClearance(cellRobot(), m, opt).check(d));
  const vision::Heightmaps with = withSurroundings(m, &seen);
  auto r = ArmClearance(cellRobot(), with, opt).check(d);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("wrist_1_link"), std::string::npos) << r.error().message;
  // Only cells the latest views did not observe take it: seen now, the table stands.
  m.known.assign(m.known.size(), 1);
  EXPECT_TRUE(ArmClearance(cellRobot(), withSurroundings(m, &seen), opt).check(d));
  // Nor what the surroundings never saw.
  seen.known[seen.index(wr, wc)] = 0;
  for (std::size_t i = 0; i < m.known.size(); ++i) m.known[i] = 0;
  EXPECT_TRUE(ArmClearance(cellRobot(), withSurroundings(m, &seen), opt).check(d));
  // No surroundings: the maps as they are.
  EXPECT_EQ(withSurroundings(m, nullptr).height_m, m.height_m);
}

TEST(ArmClearance, OutOfReachIsUnreachable) {
  const vision::Heightmaps m = flatMaps();
  const ArmClearance arm(cellRobot(), m);
  plugin::GraspDecision d;
  d.p_W = Vec3(1.6, 0.0, 0.02);
  auto r = arm.check(d);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(r.error().message.find("cannot reach"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace rfgrasp::dqn
