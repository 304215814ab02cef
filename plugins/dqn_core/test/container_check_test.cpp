// The container check on synthetic heightmaps with known answers: an open box's walls around the
// target are what it would lift; the same walls beside the target, walls with a gap, what stands
// inside the box and the target itself are not.
#include "plugins/dqn_core/container_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/vision/projection.hpp"

namespace rfgrasp::dqn {
namespace {

// A 200 x 200 px (0.4 m) table at 2 mm; every pixel starts as a candidate grasp (two rotations).
struct Scene {
  vision::Heightmaps m;
  std::vector<std::uint8_t> clear;
  Scene() {
    m.width_px = m.height_px = 200;
    m.height_m.assign(200 * 200, 0.0f);
    m.rgb.assign(3 * 200 * 200, 100);
    m.known.assign(200 * 200, 1);
    clear.assign(2 * 200 * 200, 1);
  }
  // Raises the pixels of rows [r0, r1) x cols [c0, c1) to h.
  void box(int r0, int r1, int c0, int c1, float h) {
    for (int r = r0; r < r1; ++r) {
      for (int c = c0; c < c1; ++c) m.height_m[m.index(r, c)] = h;
    }
  }
  // An open box's four walls, 3 px (6 mm) thick and h tall, around rows and cols [lo, hi).
  void ring(int lo, int hi, float h, bool gap_in_one_wall = false) {
    box(lo, lo + 3, lo, hi, h);
    box(hi - 3, hi, lo, hi, h);
    box(lo, hi, lo, lo + 3, h);
    box(lo, hi, hi - 3, hi, h);
    if (gap_in_one_wall) box(90, 110, hi - 3, hi, 0.0f);  // a 4 cm gap in the +col wall
  }
  [[nodiscard]] bool open(int r, int c) const {
    return clear[m.index(r, c)] != 0 && clear[200 * 200 + m.index(r, c)] != 0;
  }
};

// A 20 cm open box, 20 cm tall, with the target (a 4 cm cube, its tag at pixel (100, 66)) 1 cm
// from its -col wall.
Scene targetInABox(bool gap_in_one_wall = false) {
  Scene s;
  s.ring(50, 150, 0.20f, gap_in_one_wall);
  s.box(90, 110, 56, 76, 0.04f);
  return s;
}

// The check with the target's tag at pixel (row, col), the crop being the whole map.
int drop(Scene& s, int row, int col) {
  return dropContainerGrasps(s.m, s.m, s.m.pixelCenter_W(row, col), s.clear);
}

TEST(ContainerCheckTest, TheWallsOfTheBoxAroundTheTargetAreNotGrasped) {
  Scene s = targetInABox();
  s.box(120, 130, 110, 120, 0.09f);  // a 9 cm tall item standing inside, clear of the walls
  const int dropped = drop(s, 100, 66);
  EXPECT_GT(dropped, 0);
  // Every wall cell and the cells beside them (whose 3 x 3 top is the wall's) are dropped.
  for (int k = 50; k < 150; ++k) {
    EXPECT_FALSE(s.open(51, k)) << "col " << k;
    EXPECT_FALSE(s.open(k, 148)) << "row " << k;
    EXPECT_FALSE(s.open(k, 53)) << "row " << k << ", beside the wall";
  }
  EXPECT_TRUE(s.open(100, 66)) << "the target";
  EXPECT_TRUE(s.open(125, 115)) << "the item inside";
  EXPECT_TRUE(s.open(100, 100)) << "the box's floor";
  EXPECT_TRUE(s.open(20, 20)) << "the table outside";
  // Both rotations go: the count is of pixels.
  int walls = 0;
  for (int r = 0; r < 200; ++r) {
    for (int c = 0; c < 200; ++c) walls += !s.open(r, c);
  }
  EXPECT_EQ(walls, dropped);
}

TEST(ContainerCheckTest, WallsThatDoNotHoldTheTargetAreGraspedAndNoiseDoesNotOpenARing) {
  // The target on the table outside the box.
  Scene outside;
  outside.ring(50, 150, 0.20f);
  outside.box(90, 110, 20, 40, 0.04f);
  EXPECT_EQ(drop(outside, 100, 30), 0);
  // A wall whose top lost a 4 mm strip of cells to depth noise still rings the target.
  Scene noisy = targetInABox();
  noisy.box(120, 122, 147, 150, 0.0f);
  EXPECT_GT(drop(noisy, 100, 66), 0);
  EXPECT_FALSE(noisy.open(130, 148));
  // Inside walls with a 4 cm gap: no ring, nothing to carry it away in.
  Scene gap = targetInABox(/*gap_in_one_wall=*/true);
  EXPECT_EQ(drop(gap, 100, 66), 0);
  // A ring lower than the check's floor (a flat tray's 3 cm lip) is not a container.
  Scene tray;
  tray.ring(50, 150, 0.03f);
  EXPECT_EQ(drop(tray, 100, 100), 0);
  // A seed off the map checks nothing.
  EXPECT_EQ(drop(gap, -1, 66), 0);
}

TEST(ContainerCheckTest, OnlyTheRimIsTheContainersAndATallTargetIsNotInIt) {
  // A 17 cm target in a 15 cm box: nothing rises above it, and the box is left as it was.
  Scene tall;
  tall.ring(50, 150, 0.15f);
  tall.box(92, 108, 92, 108, 0.17f);
  EXPECT_EQ(drop(tall, 100, 100), 0);
  // A 4 cm target in the same box with a 6 cm item leaning on the +col wall: the rim goes, the
  // target's top and the leaning item's (part of the ring, but far below its rim) stay.
  Scene s;
  s.ring(50, 150, 0.15f);
  s.box(92, 108, 92, 108, 0.04f);
  s.box(120, 135, 135, 147, 0.06f);
  EXPECT_GT(drop(s, 100, 100), 0);
  EXPECT_FALSE(s.open(51, 100));
  EXPECT_TRUE(s.open(93, 100));
  EXPECT_TRUE(s.open(128, 140)) << "the leaning item";
}

TEST(ContainerCheckTest, ABoxTheCropCutsOffIsTracedInTheWholeMaps) {
  Scene s = targetInABox();
  // A 64 px crop around the target holds the box's -col wall but not the others.
  const geometry::Vec3 tag = s.m.pixelCenter_W(100, 66);
  const vision::Heightmaps crop = vision::cropHeightmaps(s.m, tag, 64);
  const int c0 = static_cast<int>(std::lround(crop.origin_W.x() / 0.002));
  const int r0 = static_cast<int>(std::lround(crop.origin_W.y() / 0.002));
  std::vector<std::uint8_t> clear(2 * 64 * 64, 1);
  // In the crop alone the ring is open (cut by the crop's edge): nothing is dropped.
  EXPECT_EQ(dropContainerGrasps(crop, crop, tag, clear), 0);
  EXPECT_GT(dropContainerGrasps(s.m, crop, tag, clear), 0);
  EXPECT_EQ(clear[crop.index(100 - r0, 51 - c0)], 0) << "the wall";
  EXPECT_NE(clear[crop.index(100 - r0, 66 - c0)], 0) << "the target";
}

}  // namespace
}  // namespace rfgrasp::dqn
