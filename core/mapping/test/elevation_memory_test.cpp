#include "core/mapping/elevation_memory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/vision/test/top_down_scene.hpp"

namespace rfgrasp::mapping {
namespace {

using geometry::Vec3;
using vision::Heightmaps;
using vision::HeightmapSpec;
using vision::testing::BoxScene;
using vision::testing::renderTopDown;

// 1 cm cells over x in [0.40, 1.00], y in [-0.30, 0.30].
HeightmapSpec coarseSpec() {
  HeightmapSpec s;
  s.origin_W = Vec3(0.40, -0.30, 0.0);
  s.resolution_m = 0.01;
  s.width_px = 60;
  s.height_px = 60;
  return s;
}

class ElevationMemoryTest : public ::testing::Test {
 protected:
  ElevationMemory memory_ = *ElevationMemory::create(coarseSpec());
  BoxScene box_;                // 0.05 m tall at x [0.60, 0.66], y [0.00, 0.04]
  Vec3 eye_{0.63, 0.02, 0.45};  // sees about x [0.47, 0.79], y [-0.10, 0.14]
};

TEST_F(ElevationMemoryTest, RemembersWhatWasSeenAndNothingElse) {
  const auto before = memory_.along(box_.min, box_.max, 0.01);
  EXPECT_GT(before.cells, 0);
  EXPECT_EQ(before.unseen, before.cells);
  EXPECT_EQ(before.max_height_m, 0.0f);
  EXPECT_EQ(memory_.maxHeight(), 0.0f);

  ASSERT_TRUE(memory_.observe(renderTopDown(box_, eye_)));
  EXPECT_NEAR(memory_.maxHeight(), 0.05, 1e-5);
  const auto on_box = memory_.along(Vec3(0.63, 0.02, 0), Vec3(0.63, 0.02, 0), 0.01);
  EXPECT_EQ(on_box.unseen, 0);
  EXPECT_NEAR(on_box.max_height_m, 0.05, 1e-5);
  // A line that passes 5 cm beside the box sees only table.
  const auto beside = memory_.along(Vec3(0.50, 0.09, 0), Vec3(0.75, 0.09, 0), 0.02);
  EXPECT_EQ(beside.unseen, 0);
  EXPECT_NEAR(beside.max_height_m, 0.0, 1e-5);
  // A line 2 cm in front of the box meets it with a 3.5 cm radius, not with a 1.5 cm one.
  EXPECT_NEAR(memory_.along(Vec3(0.50, -0.02, 0), Vec3(0.63, -0.02, 0), 0.035).max_height_m, 0.05,
              1e-5);
  EXPECT_NEAR(memory_.along(Vec3(0.50, -0.02, 0), Vec3(0.63, -0.02, 0), 0.015).max_height_m, 0.0,
              1e-5);
  // Out of that view: never seen.
  const auto far = memory_.along(Vec3(0.95, -0.25, 0), Vec3(0.95, -0.25, 0), 0.03);
  EXPECT_GT(far.cells, 0);
  EXPECT_EQ(far.unseen, far.cells);
}

TEST_F(ElevationMemoryTest, ALaterViewOverwritesOnlyTheCellsItSees) {
  ASSERT_TRUE(memory_.observe(renderTopDown(box_, eye_)));
  // The box is taken away; a narrow view (about 5 x 4 cm around it) sees bare table there.
  BoxScene gone;
  gone.min = Vec3(5, 5, 0);
  gone.max = Vec3(5.1, 5.1, 0.1);
  ASSERT_TRUE(memory_.observe(renderTopDown(gone, eye_, 96, 72, 900.0)));
  EXPECT_NEAR(memory_.along(Vec3(0.63, 0.02, 0), Vec3(0.63, 0.02, 0), 0.01).max_height_m, 0.0,
              1e-5);
  // A box where the narrow view does not reach is still remembered from the wide one.
  BoxScene two;
  two.min = Vec3(0.50, -0.08, 0.0);
  two.max = Vec3(0.53, -0.05, 0.12);
  memory_.clear();
  ASSERT_TRUE(memory_.observe(renderTopDown(two, eye_)));
  ASSERT_TRUE(memory_.observe(renderTopDown(gone, eye_, 96, 72, 900.0)));
  EXPECT_NEAR(memory_.along(Vec3(0.515, -0.065, 0), Vec3(0.515, -0.065, 0), 0.01).max_height_m,
              0.12, 1e-5);
}

TEST_F(ElevationMemoryTest, AViewWhoseEdgeCutsAcrossAWallKeepsItsTop) {
  // A wall 25 cm tall, 1 cm thick, 1.3 cm beside the camera's axis in x.
  BoxScene wall;
  wall.min = Vec3(0.643, -0.02, 0.0);
  wall.max = Vec3(0.653, 0.06, 0.25);
  const Vec3 at(0.645, 0.025, 0.0);  // a cell's centre, on the wall
  ASSERT_TRUE(memory_.observe(renderTopDown(wall, eye_)));
  ASSERT_NEAR(memory_.along(at, at, 0.001).max_height_m, 0.25, 1e-5);
  // A narrow view (96 px at f = 900 from 0.45 m) sees the wall's face up to about 0.21 m; its
  // top lies out of the image. The memory keeps the top.
  const hw::RgbdFrame narrow = renderTopDown(wall, eye_, 96, 72, 900.0);
  ASSERT_TRUE(memory_.observe(narrow));
  EXPECT_NEAR(memory_.along(at, at, 0.001).max_height_m, 0.25, 1e-5);
  // Without the rule that view would have set the cell to what it saw of the face.
  ElevationMemory fresh = *ElevationMemory::create(coarseSpec());
  ASSERT_TRUE(fresh.observe(narrow));
  const float face = fresh.along(at, at, 0.001).max_height_m;
  EXPECT_GT(face, 0.15f);
  EXPECT_LT(face, 0.22f);
  // Taken away, the wall stays remembered from a view that cannot see where its top was, and is
  // gone from one that does.
  BoxScene gone;
  gone.min = Vec3(5, 5, 0);
  gone.max = Vec3(5.1, 5.1, 0.1);
  ASSERT_TRUE(memory_.observe(renderTopDown(gone, eye_, 96, 72, 900.0)));
  EXPECT_NEAR(memory_.along(at, at, 0.001).max_height_m, 0.25, 1e-5);
  ASSERT_TRUE(memory_.observe(renderTopDown(gone, eye_)));
  EXPECT_NEAR(memory_.along(at, at, 0.001).max_height_m, 0.0, 1e-5);
}

TEST_F(ElevationMemoryTest, AViewOffTheGridChangesNothing) {
  ASSERT_TRUE(memory_.observe(renderTopDown(box_, eye_)));
  ASSERT_TRUE(memory_.observe(renderTopDown(box_, Vec3(3.0, 3.0, 0.45))));
  EXPECT_NEAR(memory_.along(Vec3(0.63, 0.02, 0), Vec3(0.63, 0.02, 0), 0.01).max_height_m, 0.05,
              1e-5);
}

TEST_F(ElevationMemoryTest, AHiddenDiscKeepsWhatWasSeenThereBefore) {
  // First the bare table; then a view in which something (as a held box would) stands over the
  // box's place, with that place declared hidden: only the rest of the view is taken.
  BoxScene nothing;
  nothing.min = Vec3(5, 5, 0);
  nothing.max = Vec3(5.1, 5.1, 0.1);
  ASSERT_TRUE(memory_.observe(renderTopDown(nothing, eye_)));
  const ElevationMemory::Disc hidden{Vec3(0.63, 0.02, 0.3), 0.06};
  ASSERT_TRUE(memory_.observe(renderTopDown(box_, eye_), hidden));
  const auto under = memory_.along(Vec3(0.63, 0.02, 0), Vec3(0.63, 0.02, 0), 0.05);
  EXPECT_EQ(under.unseen, 0);
  EXPECT_NEAR(under.max_height_m, 0.0, 1e-5);  // the table, as seen before
  // Without it the same view records the box.
  ASSERT_TRUE(memory_.observe(renderTopDown(box_, eye_)));
  EXPECT_NEAR(memory_.along(Vec3(0.63, 0.02, 0), Vec3(0.63, 0.02, 0), 0.01).max_height_m, 0.05,
              1e-5);
  // Outside the disc a hidden view updates as any other: a second box 10 cm away is taken.
  memory_.clear();
  BoxScene aside;
  aside.min = Vec3(0.50, -0.08, 0.0);
  aside.max = Vec3(0.53, -0.05, 0.12);
  ASSERT_TRUE(memory_.observe(renderTopDown(aside, eye_), hidden));
  EXPECT_NEAR(memory_.along(Vec3(0.515, -0.065, 0), Vec3(0.515, -0.065, 0), 0.01).max_height_m,
              0.12, 1e-5);
  const auto in_disc = memory_.along(Vec3(0.63, 0.02, 0), Vec3(0.63, 0.02, 0), 0.05);
  EXPECT_EQ(in_disc.unseen, in_disc.cells);
}

TEST_F(ElevationMemoryTest, MarkedPlacesCountAsSeenAndOccupied) {
  memory_.markOccupied(Vec3(0.90, 0.20, 0), 0.05, 0.2f);
  const auto spot = memory_.along(Vec3(0.90, 0.20, 0), Vec3(0.90, 0.20, 0), 0.04);
  EXPECT_EQ(spot.unseen, 0);
  EXPECT_EQ(spot.marked, spot.cells);
  EXPECT_NEAR(spot.max_height_m, 0.2, 1e-6);
  // Only the disc: 8 cm away is still unseen.
  const auto next = memory_.along(Vec3(0.90, 0.08, 0), Vec3(0.90, 0.08, 0), 0.02);
  EXPECT_EQ(next.unseen, next.cells);
  // A guess is not a sighting: the tallest thing seen is what frames showed.
  EXPECT_EQ(memory_.maxHeight(), 0.0f);
  ASSERT_TRUE(memory_.observe(renderTopDown(box_, eye_)));
  EXPECT_NEAR(memory_.maxHeight(), 0.05, 1e-5);
  EXPECT_EQ(memory_.map().known[memory_.map().index(50, 50)], ElevationMemory::kMarked);
}

TEST(ElevationMemoryErrorsTest, BadGridsAndFramesAreRefused) {
  HeightmapSpec bad = coarseSpec();
  bad.resolution_m = 0.0;
  EXPECT_FALSE(ElevationMemory::create(bad));
  auto memory = ElevationMemory::create(coarseSpec());
  ASSERT_TRUE(memory);
  hw::RgbdFrame f = renderTopDown(BoxScene{}, Vec3(0.63, 0.02, 0.45), 32, 24);
  f.depth_m.pop_back();
  auto r = memory->observe(f);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("depth"), std::string::npos) << r.error().message;
}

// A 20 cm box seen from 10 cm before its near face: it hides the table behind it, out to where
// the ray grazing its far top edge meets the table (x = 0.788). Those cells stay unseen, and
// each is bounded by that grazing ray, 0.2 - 1.5625 (x - 0.66) m high over it, not by the box.
TEST_F(ElevationMemoryTest, TheRaysBoundWhatAWallsShadowMayHide) {
  BoxScene tall;
  tall.max.z() = 0.20;
  const Vec3 eye(0.50, 0.02, 0.45);
  const auto before = memory_.along(Vec3(0.705, 0.025, 0), Vec3(0.705, 0.025, 0), 0.001);
  ASSERT_EQ(before.unseen, 1);
  EXPECT_TRUE(std::isinf(before.unseen_bound_m));

  ASSERT_TRUE(memory_.observe(renderTopDown(tall, eye, 640, 480, 450.0)));
  EXPECT_NEAR(memory_.maxHeight(), 0.20, 1e-5);
  const auto grazing = [](double x) { return 0.20 - 1.5625 * (x - 0.66); };
  for (const double x : {0.675, 0.705, 0.745}) {
    const Vec3 c(x, 0.025, 0.0);  // a cell centre in the shadow
    const auto cell = memory_.along(c, c, 0.001);
    ASSERT_EQ(cell.unseen, 1) << x;
    // Over the cell the grazing ray descends from grazing(x - 5 mm) to grazing(x + 5 mm); the
    // bound may sit lower than that by a step's descent and the 2 cm kept short of surfaces.
    EXPECT_LE(cell.unseen_bound_m, grazing(x - 0.005) + 1e-4) << x;
    EXPECT_GE(cell.unseen_bound_m, grazing(x + 0.005) - 0.03) << x;
    EXPECT_LT(cell.unseen_bound_m, 0.20) << x;
  }
  // Past the shadow the table is seen; off the frame nothing bounds a cell.
  EXPECT_EQ(memory_.along(Vec3(0.805, 0.025, 0), Vec3(0.805, 0.025, 0), 0.001).unseen, 0);
  const auto far = memory_.along(Vec3(0.955, -0.245, 0), Vec3(0.955, -0.245, 0), 0.001);
  ASSERT_EQ(far.unseen, 1);
  EXPECT_TRUE(std::isinf(far.unseen_bound_m));
  // An area over the shadow and beyond the frame: the larger bound counts.
  EXPECT_TRUE(std::isinf(
      memory_.along(Vec3(0.705, 0.025, 0), Vec3(0.955, -0.245, 0), 0.01).unseen_bound_m));
}

}  // namespace
}  // namespace rfgrasp::mapping
