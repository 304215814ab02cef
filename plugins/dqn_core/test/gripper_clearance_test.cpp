// The gripper clearance check on synthetic heightmaps with known answers.
#include "plugins/dqn_core/gripper_clearance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/geometry/top_down.hpp"
#include "plugins/dqn_core/dqn_policy.hpp"
#include "plugins/dqn_core/q_network.hpp"

namespace rfgrasp::dqn {
namespace {

using geometry::Vec3;

// A 200 x 200 px (0.4 m) table at 2 mm with boxes raised on it; pixel (100, 100) is the centre.
struct Table {
  vision::Heightmaps m;
  Table() {
    m.width_px = m.height_px = 200;
    m.height_m.assign(200 * 200, 0.0f);
    m.rgb.assign(3 * 200 * 200, 100);
    m.known.assign(200 * 200, 1);
  }
  // A box of height h over x in [x0, x1), y in [y0, y1) (metres from the map's corner).
  void box(double x0, double x1, double y0, double y1, float h) {
    for (int r = 0; r < 200; ++r) {
      for (int c = 0; c < 200; ++c) {
        const double x = (c + 0.5) * 0.002, y = (r + 0.5) * 0.002;
        if (x >= x0 && x < x1 && y >= y0 && y < y1) m.height_m[m.index(r, c)] = h;
      }
    }
  }
  std::vector<std::uint8_t> only(int row, int col) const {
    std::vector<std::uint8_t> mask(200 * 200, 0);
    mask[m.index(row, col)] = 1;
    return mask;
  }
  std::uint8_t clear(const std::vector<std::uint8_t>& c, int rot, int row, int col) const {
    return c[(static_cast<std::size_t>(rot) * 200 + row) * 200 + col];
  }
};

constexpr double kDepth = 0.02, kMinZ = 0.018, kClearance = 0.005;

TEST(GripperClearanceTest, LoneBlockIsClearAtEveryRotation) {
  Table t;
  t.box(0.18, 0.22, 0.18, 0.22, 0.04f);  // 4 cm cube at the centre
  const auto c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance);
  for (int k = 0; k < kRotations; ++k) {
    EXPECT_EQ(t.clear(c, k, 100, 100), kClearCameraPlus | kClearCameraMinus) << "rotation " << k;
  }
  EXPECT_NEAR(graspHeight(t.m, 100, 100, kDepth, kMinZ), 0.02, 1e-6);
  // Outside the mask nothing is claimed clear.
  EXPECT_EQ(t.clear(c, 0, 50, 50), 0);
}

TEST(GripperClearanceTest, NeighbourUnderAFingerBlocksOnlyThatClosingDirection) {
  Table t;
  t.box(0.18, 0.22, 0.18, 0.22, 0.04f);
  // A second 4 cm cube 4.6 cm to +x of the first's centre (its near face 2.6 cm away): where the
  // fingers close along x (rotation 0) the +x finger (4.25..5.25 cm out) lands on it; closing
  // along y (rotation 8) both fingers are clear of it.
  t.box(0.226, 0.266, 0.18, 0.22, 0.04f);
  const auto c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance);
  EXPECT_EQ(t.clear(c, 0, 100, 100), 0);
  EXPECT_NE(t.clear(c, 8, 100, 100), 0);
}

TEST(GripperClearanceTest, TooWideObjectIsNotClearAcrossItsWidth) {
  Table t;
  t.box(0.15, 0.25, 0.185, 0.215, 0.04f);  // 10 cm along x, 3 cm along y
  const auto c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance);
  EXPECT_EQ(t.clear(c, 0, 100, 100), 0);  // fingers 8.5 cm apart on a 10 cm side
  EXPECT_NE(t.clear(c, 8, 100, 100), 0);  // across the 3 cm side
}

TEST(GripperClearanceTest, TallWallBesideTheGraspBlocksTheBodyOrCamera) {
  Table t;
  t.box(0.19, 0.21, 0.19, 0.21, 0.03f);  // a 2 cm block, tcp at 1.8 cm
  // A 20 cm wall 7 cm to +y. Closing along y (rotation 8, u = +y), it is beyond the fingers
  // (5.25 cm, 5.85 with the margin) but under the camera when the camera is on the +u side (8
  // +- 5.25 cm out); the other wrist turn puts the camera on the -y side, clear. Closing along x,
  // the body reaches 5.1 cm and the camera 2.1 cm across (margin included): clear either way.
  t.box(0.10, 0.30, 0.27, 0.28, 0.20f);
  const auto c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance);
  EXPECT_EQ(t.clear(c, 8, 100, 100), kClearCameraMinus);
  EXPECT_EQ(t.clear(c, 0, 100, 100), kClearCameraPlus | kClearCameraMinus);
  // A second wall 7 cm to -y leaves no wrist turn.
  t.box(0.10, 0.30, 0.12, 0.13, 0.20f);
  EXPECT_EQ(t.clear(clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance), 8, 100, 100), 0);
}

TEST(GripperClearanceTest, DecisionTakesTheWristTurnThatKeepsTheCameraClear) {
  Table t;
  t.box(0.19, 0.21, 0.19, 0.21, 0.03f);
  t.box(0.10, 0.30, 0.27, 0.28, 0.20f);  // the wall 7 cm to +y
  PreparedState s;
  s.crop = t.m;
  s.mask = t.only(100, 100);
  s.clear = clearGrasps(t.m, s.mask, kDepth, kMinZ, kClearance);
  PolicyParams p;
  const auto turned = toDecision(s, Action{8, 100, 100, 1.0f}, p);
  EXPECT_NEAR(turned.yaw_rad, graspYaw(8) + M_PI, 1e-12);
  // The camera then sits at tool -y: Rz(yaw) (0, 0.08, 0) after Rx(pi), i.e. on the -y side.
  EXPECT_LT(std::sin(turned.yaw_rad + M_PI / 2), 0.0);
  const auto straight = toDecision(s, Action{0, 100, 100, 1.0f}, p);
  EXPECT_NEAR(straight.yaw_rad, graspYaw(0), 1e-12);
}

TEST(GripperClearanceTest, BestActionPrefersClearGrasps) {
  const auto maps = cannedBlockMaps(Vec3(0.6, 0.0, 0.02), Vec3(0.04, 0.04, 0.04));
  Focus focus;
  focus.center_W = Vec3(0.6, 0.0, 0.0);
  PolicyParams p;
  p.crop_px = 64;
  p.mask_side_m = 0.11;
  p.min_grip_width_m = 0.0;  // the grasps below are on bare table (ThinRimAndAir... drops them)
  auto s = prepareState(maps, focus, p);
  ASSERT_TRUE(s);
  ASSERT_EQ(s->clear.size(), static_cast<std::size_t>(kRotations) * 64 * 64);
  QMaps q;
  q.size_px = 64;
  q.q.assign(kRotations * 64 * 64, 0.0f);
  // The block spans about pixels 22..41 of the 64 px crop. On the table 14 px to its left
  // (row 32, col 8), fingers closing along x put the +x finger (23.75 px out) on the block's
  // top: not clear; closing along y both fingers, the body and the camera stay over the table.
  const std::size_t along_x = (0 * 64 + 32) * 64 + 8, along_y = (8 * 64 + 32) * 64 + 8;
  ASSERT_NE(s->clear[along_y], 0);
  ASSERT_EQ(s->clear[along_x], 0);
  q.q[along_x] = 0.9f;
  q.q[along_y] = 0.4f;
  const Action a = bestAction(q, *s);
  EXPECT_EQ(a.rotation, 8);
  EXPECT_FLOAT_EQ(maxQ(q, *s), 0.4f);
  // Unchecked, the higher Q wins.
  EXPECT_EQ(bestAction(q, s->mask).rotation, 0);
  // Nothing clear: no action (the plugin then refuses to grasp rather than collide).
  std::fill(s->clear.begin(), s->clear.end(), 0);
  EXPECT_FALSE(std::isfinite(bestAction(q, *s).q));
}

TEST(GripperClearanceTest, ThinRimAndAirAreNotGraspsWhereAnItemIs) {
  constexpr double kMinGrip = 0.02;
  Table t;
  // A 3 cm cube (the smallest item) at the centre: grasped at every rotation.
  t.box(0.185, 0.215, 0.185, 0.215, 0.03f);
  auto c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip);
  for (int k = 0; k < kRotations; ++k) EXPECT_NE(t.clear(c, k, 100, 100), 0) << "rotation " << k;
  // Bare table at (40, 40): nothing between the fingers, the fingers would close on air.
  c = clearGrasps(t.m, t.only(40, 40), kDepth, kMinZ, kClearance, kMinGrip);
  for (int k = 0; k < kRotations; ++k) EXPECT_EQ(t.clear(c, k, 40, 40), 0) << "rotation " << k;
  EXPECT_NE(clearGrasps(t.m, t.only(40, 40), kDepth, kMinZ, kClearance)[40 * 200 + 40], 0)
      << "without the width test the empty table is clear";
  // An 8 mm wall 20 cm tall along y at x = 0.30 m (col 150): a grasp on its top closes on
  // 8 mm, across it (rotation 0) and at a slant (rotation 3, 34 degrees off), not along it.
  Table w;
  w.box(0.296, 0.304, 0.02, 0.38, 0.20f);
  c = clearGrasps(w.m, w.only(100, 150), kDepth, kMinZ, kClearance, kMinGrip);
  EXPECT_EQ(w.clear(c, 0, 100, 150), 0);
  EXPECT_EQ(w.clear(c, 3, 100, 150), 0);
  // With no width test the rim grasp across the wall passes the clearance check.
  EXPECT_NE(w.clear(clearGrasps(w.m, w.only(100, 150), kDepth, kMinZ, kClearance), 0, 100, 150), 0);
  // Cells that were filled (not observed) do not count: a cube only guessed at is air.
  t.m.known.assign(t.m.known.size(), 0);
  c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip);
  EXPECT_EQ(t.clear(c, 0, 100, 100), 0);
}

TEST(GripperClearanceTest, BesideATallWallOnlyALeanAwayFromItClears) {
  constexpr double kMinGrip = 0.02;
  const std::vector<double> leans{0.3, 0.5};
  Table t;
  // A 4 cm cube, 9 cm tall, at the centre; 1 cm beyond its +y face a wall 20 cm tall, 1 cm
  // thick, along x: straight down, the gripper's body (9 cm across, 7.5 cm along the closing
  // direction, 6.5 cm above the fingertips) meets the wall whichever way it turns.
  t.box(0.18, 0.22, 0.18, 0.22, 0.09f);
  t.box(0.02, 0.38, 0.23, 0.24, 0.20f);
  const auto upright = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip);
  for (int k = 0; k < kRotations; ++k) EXPECT_EQ(t.clear(upright, k, 100, 100), 0) << k;
  const auto c = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip, leans);
  int leaning = 0;
  for (int k = 0; k < kRotations; ++k) {
    const std::uint8_t bits = t.clear(c, k, 100, 100);
    if (bits == 0) continue;
    ++leaning;
    const double a = rotationAngle(k), lean = leanOf(bits, leans);
    // The top tips toward lean * (left of u) = lean * (-sin a, cos a): away from the wall (-y).
    EXPECT_LT(lean * std::cos(a), 0.0) << "rotation " << k;
    // The fingers close along the wall: across it, the one beyond the cube stands in the wall.
    EXPECT_LT(std::abs(std::sin(a)), 0.5) << "rotation " << k;
  }
  EXPECT_GT(leaning, 0);
  // Along x (rotation 0) the smaller lean is enough.
  EXPECT_DOUBLE_EQ(std::abs(leanOf(t.clear(c, 0, 100, 100), leans)), 0.3);
  // A lone cube is still grasped straight down.
  Table lone;
  lone.box(0.18, 0.22, 0.18, 0.22, 0.09f);
  const auto l =
      clearGrasps(lone.m, lone.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip, leans);
  for (int k = 0; k < kRotations; ++k) {
    EXPECT_EQ(l.at(static_cast<std::size_t>(k) * 200 * 200 + 100 * 200 + 100),
              kClearCameraPlus | kClearCameraMinus)
        << k;
  }
}

TEST(GripperClearanceTest, TheDecisionLeansTheToolsTopAwayFromTheWall) {
  const std::vector<double> leans{0.3, 0.5};
  Table t;
  t.box(0.18, 0.22, 0.18, 0.22, 0.09f);
  t.box(0.02, 0.38, 0.23, 0.24, 0.20f);
  PreparedState s;
  s.crop = t.m;
  s.mask = t.only(100, 100);
  s.clear = clearGrasps(t.m, s.mask, kDepth, kMinZ, kClearance, 0.02, leans);
  PolicyParams params;
  params.leans_rad = leans;
  for (int k = 0; k < kRotations; ++k) {
    if (t.clear(s.clear, k, 100, 100) == 0) continue;
    const plugin::GraspDecision d = toDecision(s, Action{k, 100, 100, 1.0f}, params);
    EXPECT_NEAR(std::abs(d.tilt_rad), std::abs(leanOf(t.clear(s.clear, k, 100, 100), leans)),
                1e-12);
    // The flange, 0.155 m up the tool from the tcp, stands off the wall's side.
    const geometry::Pose T = geometry::graspPose(d.p_W, d.yaw_rad, {d.tilt_rad, d.pitch_rad});
    const Vec3 flange = T * Vec3(0, 0, -0.155);
    EXPECT_LT(flange.y(), d.p_W.y() - 0.03) << "rotation " << k;
    EXPECT_GT(flange.z(), d.p_W.z() + 0.1) << "rotation " << k;
    // The wrist camera on the side the clearance bits allow: along the wall, not toward it.
    const Vec3 camera = T * Vec3(0, -0.08, 0.03 - 0.155);
    EXPECT_LT(camera.y(), 0.23) << "rotation " << k;
  }
}

TEST(GripperClearanceTest, AtTheBottomOfABinAPitchLiftsTheCameraOverItsWall) {
  const std::vector<double> leans{0.3, 0.5};
  Table t;
  // A 4 cm cube, 7 cm tall, in the middle of a bin 18 cm wide inside and 18 cm deep. Straight
  // down the tcp is at 5 cm, the camera's underside at 17.25 cm, and it reaches 13.25 cm out
  // along the closing direction: past the wall (9 cm out, 12.7 cm on the diagonal) whichever
  // way the gripper turns, and leaning about the closing direction only lowers it.
  t.box(0.18, 0.22, 0.18, 0.22, 0.07f);
  t.box(0.10, 0.30, 0.10, 0.11, 0.18f);
  t.box(0.10, 0.30, 0.29, 0.30, 0.18f);
  t.box(0.10, 0.11, 0.10, 0.30, 0.18f);
  t.box(0.29, 0.30, 0.10, 0.30, 0.18f);
  constexpr double kMinGrip = 0.02;
  const auto upright = clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip);
  for (int k = 0; k < kRotations; ++k) EXPECT_EQ(t.clear(upright, k, 100, 100), 0) << k;
  // Reached down its axis from the engine's approach height, a pitched gripper's lower finger
  // starts out beyond the wall, below its top, and comes in through it: no grasp clears.
  const auto approached =
      clearGrasps(t.m, t.only(100, 100), kDepth, kMinZ, kClearance, kMinGrip, leans);
  for (int k = 0; k < kRotations; ++k) EXPECT_EQ(t.clear(approached, k, 100, 100), 0) << k;
  // At the grasp itself a pitch lifts the camera over the wall.
  GripperFootprint at_grasp;
  at_grasp.lean_approach_m = 0.0;
  PreparedState s;
  s.crop = t.m;
  s.mask = t.only(100, 100);
  s.clear = clearGrasps(t.m, s.mask, kDepth, kMinZ, kClearance, kMinGrip, leans, at_grasp);
  PolicyParams params;
  params.leans_rad = leans;
  int pitched = 0;
  for (int k = 0; k < kRotations; ++k) {
    const std::uint8_t bits = t.clear(s.clear, k, 100, 100);
    if (bits == 0) continue;
    ++pitched;
    EXPECT_EQ(leanOf(bits, leans), 0.0) << "rotation " << k;
    EXPECT_NE(pitchOf(bits, leans), 0.0) << "rotation " << k;
    const plugin::GraspDecision d = toDecision(s, Action{k, 100, 100, 1.0f}, params);
    EXPECT_EQ(d.tilt_rad, 0.0);
    EXPECT_NEAR(std::abs(d.pitch_rad), std::abs(pitchOf(bits, leans)), 1e-12);
    // The camera (on the tool's -y side, its underside 0.1225 m up the tool) has its far end,
    // 0.1325 m out, above the wall's top, and the flange stays inside the bin.
    const geometry::Pose T = geometry::graspPose(d.p_W, d.yaw_rad, {d.tilt_rad, d.pitch_rad});
    const Vec3 far_end = T * Vec3(0, -0.1325, -0.1225);
    EXPECT_GT(far_end.z(), 0.18 + kClearance) << "rotation " << k;
    const Vec3 flange = T * Vec3(0, 0, -0.155);
    EXPECT_LT((flange - Vec3(0.2, 0.2, 0.0)).head<2>().lpNorm<Eigen::Infinity>(), 0.09)
        << "rotation " << k;
  }
  EXPECT_GT(pitched, 0);
}

}  // namespace
}  // namespace rfgrasp::dqn
