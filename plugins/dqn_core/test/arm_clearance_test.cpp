#include "plugins/dqn_core/arm_clearance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/top_down.hpp"
#include "core/robot/test/robot_test_support.hpp"
#include "plugins/dqn_core/dqn_policy.hpp"
#include "plugins/dqn_core/gripper_clearance.hpp"
#include "plugins/dqn_core/q_network.hpp"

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

// Marks every cell whose centre lies within `half` (x, y) of `c` as not observed by the
// latest views, filled with `fill`.
void unobserve(vision::Heightmaps& m, const Vec3& c, double half, float fill) {
  for (int r = 0; r < m.height_px; ++r) {
    for (int col = 0; col < m.width_px; ++col) {
      const Vec3 p = m.pixelCenter_W(r, col) - c;
      if (std::abs(p.x()) < half && std::abs(p.y()) < half) {
        m.known[m.index(r, col)] = 0;
        m.height_m[m.index(r, col)] = fill;
      }
    }
  }
}

// What a task saw of the table on its own 1 cm grid (the engine's elevation memory over the
// workspace): every cell seen, at the table.
vision::Heightmaps seenTable() {
  vision::Heightmaps seen;
  seen.origin_W = Vec3(0.25, -0.6, 0.0);
  seen.resolution_m = 0.01;
  seen.width_px = 80;
  seen.height_px = 120;
  seen.height_m.assign(80 * 120, 0.0f);
  seen.known.assign(80 * 120, 1);
  return seen;
}

using robot::test::cellModel;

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
  const ArmClearance arm(cellModel(), m);
  plugin::GraspDecision d;
  d.p_W = Vec3(0.6, 0.0, 0.02);
  EXPECT_TRUE(arm.check(d)) << arm.check(d).error().message;
}

// Where the wrist's first link is, with the tcp at a top-down grasp at p (yaw 0) on the
// check's IK branch: one of the robot's spheres.
Vec3 wristAtGrasp(const Vec3& p, const ArmCheckOptions& opt) {
  auto q = cellModel().inverseKinematicsNearest(geometry::topDownPose(p, 0.0), opt.seed_q);
  EXPECT_TRUE(q);
  Vec3 wrist = Vec3::Zero();
  for (const robot::PlacedSphere& s : cellModel().placedSpheres(q.value_or(opt.seed_q))) {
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
  const ArmClearance arm(cellModel(), m, opt);
  auto r = arm.check(d);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(r.error().message.find("wrist_1_link"), std::string::npos) << r.error().message;
  // The same wall mirrored to the tool's other side, away from every link, clears.
  vision::Heightmaps mirrored = flatMaps();
  raise(mirrored, Vec3(2 * d.p_W.x() - wrist.x(), 2 * d.p_W.y() - wrist.y(), 0), 0.005, 0.005,
        static_cast<float>(wrist.z()));
  const ArmClearance arm2(cellModel(), mirrored, opt);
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
  unobserve(m, wrist, 0.03, 0.0f);
  vision::Heightmaps seen = seenTable();
  const int wc = static_cast<int>(std::floor((wrist.x() - 0.25) / 0.01));
  const int wr = static_cast<int>(std::floor((wrist.y() + 0.6) / 0.01));
  seen.height_m[seen.index(wr, wc)] = static_cast<float>(wrist.z());
  EXPECT_TRUE(ArmClearance(cellModel(), m, opt).check(d));
  const vision::Heightmaps with = withSurroundings(m, &seen);
  auto r = ArmClearance(cellModel(), with, opt).check(d);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("wrist_1_link"), std::string::npos) << r.error().message;
  // Only cells the latest views did not observe take it: seen now, the table stands.
  m.known.assign(m.known.size(), 1);
  EXPECT_TRUE(ArmClearance(cellModel(), withSurroundings(m, &seen), opt).check(d));
  // Nor what the surroundings never saw.
  seen.known[seen.index(wr, wc)] = 0;
  for (std::size_t i = 0; i < m.known.size(); ++i) m.known[i] = 0;
  EXPECT_TRUE(ArmClearance(cellModel(), withSurroundings(m, &seen), opt).check(d));
  // No surroundings: the maps as they are.
  EXPECT_EQ(withSurroundings(m, nullptr).height_m, m.height_m);
}

// Behind a tall wall the latest views see nothing, and the fill slopes down from the wall's
// top over the floor there; where a frame earlier in the task saw that floor, the floor stands.
TEST(ArmClearance, TheFloorTheTaskSawBeatsTheFillOfAWallsShadow) {
  plugin::GraspDecision d;
  d.p_W = Vec3(0.6, 0.0, 0.02);
  ArmCheckOptions opt;
  const Vec3 wrist = wristAtGrasp(d.p_W, opt);
  vision::Heightmaps m = flatMaps();
  unobserve(m, wrist, 0.03, static_cast<float>(wrist.z()));  // the fill at the wrist's height
  EXPECT_FALSE(ArmClearance(cellModel(), m, opt).check(d));
  vision::Heightmaps seen = seenTable();
  const vision::Heightmaps with = withSurroundings(m, &seen);
  EXPECT_TRUE(ArmClearance(cellModel(), with, opt).check(d));
  // Where the task saw nothing either, the fill stays.
  seen.known.assign(seen.known.size(), 0);
  auto r = ArmClearance(cellModel(), withSurroundings(m, &seen), opt).check(d);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("wrist_1_link"), std::string::npos) << r.error().message;
}

// The margin is the heightmap's, not the links': the check takes the links' URDF cylinders as
// they are. A wall a few millimetres under the wrist's cylinder (more than the margin and a
// cell's half diagonal) leaves the grasp to the arm; one within the margin of it does not.
TEST(ArmClearance, AWallJustUnderTheWristsCylinderClears) {
  plugin::GraspDecision d;
  d.p_W = Vec3(0.6, 0.0, 0.02);
  const ArmCheckOptions opt;
  auto q = cellModel().inverseKinematicsNearest(geometry::topDownPose(d.p_W, 0.0), opt.seed_q);
  ASSERT_TRUE(q);
  // The wrist's first link: straight down its axis lies level, its lowest line R under it.
  const robot::CollisionShape* wrist = nullptr;
  for (const auto& s : cellModel().collisionShapes()) {
    if (s.link == "wrist_1_link") wrist = &s;
  }
  ASSERT_NE(wrist, nullptr);
  ASSERT_EQ(wrist->kind, robot::CollisionShape::Kind::kCylinder);
  const geometry::Pose T = *cellModel().linkPose(*q, "wrist_1_link") * wrist->T_L_S;
  ASSERT_LT(std::abs(T.linear().col(2).z()), 1e-6);
  const Vec3 under = T.translation() - Vec3(0, 0, wrist->size_m.x());  // the lowest line's middle
  const auto wallTo = [&](double top_m) {
    vision::Heightmaps m = flatMaps();
    raise(m, Vec3(under.x(), under.y(), 0), 0.005, 0.005, static_cast<float>(top_m));
    return ArmClearance(cellModel(), m, opt).check(d);
  };
  const double grow = opt.margin_m + 0.002 * std::sqrt(0.5);
  EXPECT_TRUE(wallTo(under.z() - grow - 0.001)) << wallTo(under.z() - grow - 0.001).error().message;
  auto r = wallTo(under.z() - opt.margin_m + 0.001);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("wrist_1_link"), std::string::npos) << r.error().message;
}

// A cylinder of 5 cm radius lying along x, its axis 10 cm above the table from x = 0.5 to 0.7:
// exact answers beneath it, beside it and beyond its flat ends (where a cover of spheres would
// bulge out by centimetres).
TEST(CylinderHitsHeightmap, ExactAnswersBelowBesideAndBeyondItsEnds) {
  const Vec3 a(0.5, 0.001, 0.10), u(1, 0, 0);  // the axis over the centres of a row of cells
  const double grow = 0.002 * std::sqrt(0.5);  // every cell by its whole footprint
  const auto column = [&](const Vec3& at, double h) {
    vision::Heightmaps m = flatMaps();
    raise(m, at, 0.0005, 0.0005, static_cast<float>(h));  // the one cell whose centre is `at`
    return cylinderHitsHeightmap(m, a, u, 0.2, 0.05);
  };
  // Under the middle: up to the cylinder's underside, 5 cm.
  EXPECT_FALSE(column(Vec3(0.601, 0.001, 0), 0.05 - grow - 0.0005));
  EXPECT_TRUE(column(Vec3(0.601, 0.001, 0), 0.05 - grow + 0.0005));
  EXPECT_TRUE(column(Vec3(0.601, 0.001, 0), 0.3));
  // 3 cm to the side, the underside is at 10 - sqrt(5^2 - 3^2) = 6 cm.
  EXPECT_FALSE(column(Vec3(0.601, 0.031, 0), 0.06 - 0.003));
  EXPECT_TRUE(column(Vec3(0.601, 0.031, 0), 0.06));
  // Beside it and beyond its end, a tall column clears.
  EXPECT_FALSE(column(Vec3(0.601, 0.057, 0), 0.3));
  EXPECT_FALSE(column(Vec3(0.705, 0.001, 0), 0.3));
  EXPECT_TRUE(column(Vec3(0.699, 0.001, 0), 0.3));
  // Tilted 45 degrees down toward +x: over the lower end the underside is at the end's rim.
  const Vec3 tilted = Vec3(1, 0, -1).normalized();
  vision::Heightmaps m = flatMaps();
  const Vec3 a2(0.5, 0.001, 0.25);
  const Vec3 low_end = a2 + 0.1 * tilted;                          // the axis ends at z = 0.179
  const Vec3 rim = low_end + 0.05 * Vec3(-1, 0, -1).normalized();  // the lowest point
  const double rim_z = rim.z();
  raise(m, Vec3(rim.x(), rim.y(), 0), 0.0005, 0.0005, static_cast<float>(rim_z - 0.004));
  EXPECT_FALSE(cylinderHitsHeightmap(m, a2, tilted, 0.1, 0.05));
  raise(m, Vec3(rim.x(), rim.y(), 0), 0.0005, 0.0005, static_cast<float>(rim_z));
  EXPECT_TRUE(cylinderHitsHeightmap(m, a2, tilted, 0.1, 0.05));
}

TEST(ArmClearance, OutOfReachIsUnreachable) {
  const vision::Heightmaps m = flatMaps();
  const ArmClearance arm(cellModel(), m);
  plugin::GraspDecision d;
  d.p_W = Vec3(1.6, 0.0, 0.02);
  auto r = arm.check(d);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(r.error().message.find("cannot reach"), std::string::npos) << r.error().message;
}

// The wall under the wrist of the grasp straight down at the map's centre pixel: the gripper
// clears there at every rotation (the wall is far from it), the arm does not.
struct WallUnderTheWrist {
  std::vector<double> leans{0.5};
  PreparedState s;
  PolicyParams params;
  QMaps q;
  std::size_t plane = 0, pixel = 0;
  WallUnderTheWrist() {
    params.leans_rad = leans;
    s.crop = flatMaps();
    const int S = s.crop.width_px;
    plane = static_cast<std::size_t>(S) * S;
    pixel = s.crop.index(150, 150);
    s.mask.assign(plane, 0);
    s.mask[pixel] = 1;
    s.clear.assign(kRotations * plane, 0);
    q.size_px = S;
    q.q.assign(kRotations * plane, 0.0f);
    const plugin::GraspDecision upright = toDecision(s, Action{0, 150, 150, 1.0f}, params);
    const Vec3 wrist = wristAtGrasp(upright.p_W, params.arm);
    raise(s.crop, Vec3(wrist.x(), wrist.y(), 0), 0.005, 0.005, static_cast<float>(wrist.z()));
  }
};

TEST(ChooseAction, AGraspTheArmDoesNotClearStraightDownIsTriedLeaning) {
  WallUnderTheWrist w;
  // Only the grasp straight down at rotation 0 is a candidate.
  w.s.clear[w.pixel] = kClearCameraPlus | kClearCameraMinus;
  w.q.q[w.pixel] = 1.0f;
  const ArmClearance arm(cellModel(), w.s.crop, w.params.arm);
  ASSERT_FALSE(arm.check(toDecision(w.s, Action{0, 150, 150, 1.0f}, w.params)));
  // Every lean the gripper clears in there: the tilts, either way (the table is flat around
  // the grasp); not the pitches, which at the grasp's height, 1.8 cm, put a fingertip 2.3 cm
  // lower. The first of them that the arm clears is taken.
  LeaningClearance leaning(w.s.crop, w.params.grasp_depth_m, w.params.min_tcp_z_m,
                           w.params.collision_clearance_m, w.leans);
  const std::vector<std::uint8_t> options = leaning.leans(0, 150, 150);
  ASSERT_EQ(options.size(), 2u);
  for (const std::uint8_t bits : options) {
    EXPECT_DOUBLE_EQ(std::abs(leanOf(bits, w.leans)), 0.5);
    EXPECT_EQ(pitchOf(bits, w.leans), 0.0);
  }
  std::uint8_t expected = 0;
  for (const std::uint8_t bits : options) {
    Action a{0, 150, 150, 1.0f};
    a.lean_bits = bits;
    if (arm.check(toDecision(w.s, a, w.params))) {
      expected = bits;
      break;
    }
  }
  ASSERT_NE(expected, 0) << "no lean clears the wall: the test's scene is wrong";
  std::string why;
  const Action a = chooseAction(w.q, w.s, w.params, &arm, &why);
  ASSERT_TRUE(std::isfinite(a.q)) << why;
  EXPECT_EQ(a.rotation, 0);
  EXPECT_EQ(a.lean_bits, expected);
  const plugin::GraspDecision d = toDecision(w.s, a, w.params);
  EXPECT_TRUE(d.tilt_rad != 0.0 || d.pitch_rad != 0.0);
  EXPECT_TRUE(arm.check(d));
  // Without leans the policy gives up on that grasp.
  PolicyParams upright_only = w.params;
  upright_only.leans_rad.clear();
  EXPECT_FALSE(std::isfinite(chooseAction(w.q, w.s, upright_only, &arm).q));
}

TEST(ChooseAction, ALeaningGraspIsCheckedByItselfWhereItsPixelFailsStraightDown) {
  // The pixel's grasps as the clearance check left them: leaning 0.5 rad at every rotation but
  // the first, each way in turn, in descending Q after the one straight down. That pixel's
  // failing straight down does not rule out its leaning grasps.
  WallUnderTheWrist w;
  for (int k = 1; k < kRotations; ++k) {
    w.s.clear[k * w.plane + w.pixel] = withLean(kClearCameraPlus, 0, k % 2);
    w.q.q[k * w.plane + w.pixel] = 1.0f - 0.01f * static_cast<float>(k);
  }
  PolicyParams params = w.params;
  const ArmClearance arm(cellModel(), w.s.crop, params.arm);
  // The first leaning grasp, in descending Q, that the arm reaches clear of the wall.
  int expected = -1;
  for (int k = 1; k < kRotations && expected < 0; ++k) {
    if (arm.check(toDecision(w.s, Action{k, 150, 150, 0.0f}, params))) expected = k;
  }
  ASSERT_GE(expected, 1) << "no lean clears the wall: the test's scene is wrong";
  std::string why;
  const Action a = chooseAction(w.q, w.s, params, &arm, &why);
  ASSERT_TRUE(std::isfinite(a.q)) << why;
  EXPECT_EQ(a.rotation, expected);
  EXPECT_EQ(a.lean_bits, 0);
  EXPECT_NE(toDecision(w.s, a, params).tilt_rad, 0.0);
}

}  // namespace
}  // namespace rfgrasp::dqn
