#include "core/vision/projection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "core/vision/test/top_down_scene.hpp"

namespace rfgrasp::vision {
namespace {

using geometry::Vec3;
using testing::BoxScene;
using testing::renderTopDown;

HeightmapSpec smallSpec() {
  HeightmapSpec s;
  s.origin_W = Vec3(0.50, -0.10, 0.0);
  s.resolution_m = 0.002;
  s.width_px = 150;   // x in [0.50, 0.80]
  s.height_px = 100;  // y in [-0.10, 0.10]
  return s;
}

class ProjectionTest : public ::testing::Test {
 protected:
  BoxScene scene_;
  Vec3 eye_{0.63, 0.02, 0.45};
};

TEST_F(ProjectionTest, BoxOnTableGivesExactHeights) {
  const hw::RgbdFrame f = renderTopDown(scene_, eye_);
  auto maps = buildHeightmaps(std::span(&f, 1), smallSpec());
  ASSERT_TRUE(maps) << maps.error().message;
  ASSERT_EQ(maps->width_px, 150);
  ASSERT_EQ(maps->height_px, 100);
  int inside = 0, outside = 0;
  for (int r = 0; r < maps->height_px; ++r) {
    for (int c = 0; c < maps->width_px; ++c) {
      const Vec3 q = maps->pixelCenter_W(r, c);
      const std::size_t i = maps->index(r, c);
      // Cells a full pixel inside the box's footprint see its top; a pixel outside, the table
      // (perspective shows the side faces in the ring between).
      const bool in = q.x() > scene_.min.x() + 0.002 && q.x() < scene_.max.x() - 0.002 &&
                      q.y() > scene_.min.y() + 0.002 && q.y() < scene_.max.y() - 0.002;
      const bool out = q.x() < scene_.min.x() - 0.004 || q.x() > scene_.max.x() + 0.004 ||
                       q.y() < scene_.min.y() - 0.004 || q.y() > scene_.max.y() + 0.004;
      if (in) {
        ++inside;
        EXPECT_NEAR(maps->height_m[i], 0.05, 1e-6) << r << "," << c;
        EXPECT_EQ(maps->known[i], 1);
        EXPECT_EQ(maps->rgb[3 * i], 200);
      } else if (out) {
        ++outside;
        EXPECT_NEAR(maps->height_m[i], 0.0, 1e-6) << r << "," << c;
        EXPECT_EQ(maps->rgb[3 * i], 120);
      }
    }
  }
  EXPECT_EQ(inside, 28 * 18);  // (60 - 4) / 2 by (40 - 4) / 2 cells
  EXPECT_GT(outside, 10000);
}

TEST_F(ProjectionTest, PixelGridIsAnchoredAtTheOrigin) {
  // The box's footprint edges lie on cell boundaries: x = 0.60 is column 50, y = 0 is row 50.
  const hw::RgbdFrame f = renderTopDown(scene_, eye_);
  auto maps = buildHeightmaps(std::span(&f, 1), smallSpec());
  ASSERT_TRUE(maps);
  // The top is seen in the cells of columns 50..79 and rows 50..69 (at least the inner ones).
  EXPECT_NEAR(maps->height_m[maps->index(60, 51)], 0.05, 1e-6);
  EXPECT_NEAR(maps->height_m[maps->index(60, 78)], 0.05, 1e-6);
  EXPECT_NEAR(maps->height_m[maps->index(60, 47)], 0.0, 1e-6);
  EXPECT_NEAR(maps->height_m[maps->index(60, 82)], 0.0, 1e-6);
}

TEST_F(ProjectionTest, InvalidDepthIsFilledFromNeighboursAndMarkedUnknown) {
  hw::RgbdFrame f = renderTopDown(scene_, eye_);
  // Invalidate every depth pixel that sees the box's top in its middle third.
  const auto& K = f.intrinsics;
  int dropped = 0;
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width_px + u;
      const Vec3 p = f.T_W_C * Vec3((u - K.cx_px) / K.fx_px * f.depth_m[i],
                                    (v - K.cy_px) / K.fy_px * f.depth_m[i], f.depth_m[i]);
      if (p.x() > 0.62 && p.x() < 0.64 && p.y() > 0.01 && p.y() < 0.03) {
        f.depth_m[i] = 0.0f;
        ++dropped;
      }
    }
  }
  ASSERT_GT(dropped, 100);
  auto maps = buildHeightmaps(std::span(&f, 1), smallSpec());
  ASSERT_TRUE(maps);
  const std::size_t hole = maps->index(60, 65);  // x = 0.631, y = 0.021
  EXPECT_EQ(maps->known[hole], 0);
  EXPECT_NEAR(maps->height_m[hole], 0.05, 1e-6);  // surrounded by the box's top
  EXPECT_EQ(maps->rgb[3 * hole], 200);
  EXPECT_EQ(maps->known[maps->index(60, 52)], 1);
}

TEST_F(ProjectionTest, SeveralFramesKeepTheHighestPoint) {
  // One frame sees only the table (the box moved away), the other the box: the union keeps the
  // box's top, whatever the order.
  BoxScene empty;
  empty.min = Vec3(5, 5, 0);
  empty.max = Vec3(5.1, 5.1, 0.1);
  const hw::RgbdFrame a = renderTopDown(empty, eye_);
  const hw::RgbdFrame b = renderTopDown(scene_, eye_ + Vec3(0.03, 0.0, 0.0));
  for (const auto& frames : {std::vector<hw::RgbdFrame>{a, b}, std::vector<hw::RgbdFrame>{b, a}}) {
    auto maps = buildHeightmaps(frames, smallSpec());
    ASSERT_TRUE(maps);
    EXPECT_NEAR(maps->height_m[maps->index(60, 65)], 0.05, 1e-6);
    EXPECT_EQ(maps->rgb[3 * maps->index(60, 65)], 200);
  }
}

TEST_F(ProjectionTest, UnreachedCellsAreBareTable) {
  const hw::RgbdFrame f = renderTopDown(scene_, eye_, 64, 48, 900.0);  // sees ~3 x 2 cm only
  HeightmapSpec spec = smallSpec();
  spec.max_fill_passes = 2;
  spec.fill_rgb = {1, 2, 3};
  auto maps = buildHeightmaps(std::span(&f, 1), spec);
  ASSERT_TRUE(maps);
  const std::size_t far = maps->index(0, 0);
  EXPECT_EQ(maps->known[far], 0);
  EXPECT_EQ(maps->height_m[far], 0.0f);
  EXPECT_EQ(maps->rgb[3 * far + 2], 3);
}

TEST_F(ProjectionTest, BadInputsAreRefusedWithMessages) {
  hw::RgbdFrame f = renderTopDown(scene_, eye_, 32, 24);
  f.rgb.pop_back();
  auto r = buildHeightmaps(std::span(&f, 1), smallSpec());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("rgb"), std::string::npos) << r.error().message;

  const hw::RgbdFrame g = renderTopDown(scene_, eye_, 32, 24);
  HeightmapSpec elsewhere = smallSpec();
  elsewhere.origin_W = Vec3(2.0, 2.0, 0.0);
  auto r2 = buildHeightmaps(std::span(&g, 1), elsewhere);
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().message.find("inside the heightmap"), std::string::npos);

  HeightmapSpec bad = smallSpec();
  bad.resolution_m = 0.0;
  EXPECT_FALSE(buildHeightmaps(std::span(&g, 1), bad));
  EXPECT_FALSE(buildHeightmaps(std::span<const hw::RgbdFrame>(), smallSpec()));
}

TEST_F(ProjectionTest, CropCopiesAWindowAndPadsOutside) {
  const hw::RgbdFrame f = renderTopDown(scene_, eye_);
  auto maps = buildHeightmaps(std::span(&f, 1), smallSpec());
  ASSERT_TRUE(maps);
  const Heightmaps crop = cropHeightmaps(*maps, Vec3(0.63, 0.02, 0), 40);
  ASSERT_EQ(crop.width_px, 40);
  // Centred: pixel corner (20, 20) is at the centre.
  EXPECT_NEAR(crop.origin_W.x(), 0.63 - 0.04, 1e-9);
  EXPECT_NEAR(crop.origin_W.y(), 0.02 - 0.04, 1e-9);
  EXPECT_NEAR(crop.height_m[crop.index(20, 20)], 0.05, 1e-6);
  const Heightmaps edge = cropHeightmaps(*maps, Vec3(0.50, -0.10, 0), 10);
  EXPECT_EQ(edge.known[edge.index(0, 0)], 0);  // outside the source
  EXPECT_EQ(edge.height_m[edge.index(0, 0)], 0.0f);
  EXPECT_EQ(edge.known[edge.index(7, 7)], 1);
}

TEST_F(ProjectionTest, ConnectedReachSpansTheGraspedSurface) {
  const hw::RgbdFrame f = renderTopDown(scene_, eye_);
  auto maps = buildHeightmaps(std::span(&f, 1), smallSpec());
  ASSERT_TRUE(maps);
  // The box's top (6 x 4 cm) from its centre: to its farthest cell centre, 2.9 cm x 1.9 cm away,
  // and the few filled shadow cells at its edges (they take its height in part).
  const double top = connectedReach(*maps, Vec3(0.63, 0.02, 0.05), 0.04, 0.3);
  EXPECT_GE(top, std::hypot(0.029, 0.019));
  EXPECT_LE(top, std::hypot(0.029, 0.019) + 0.005);
  // From 8 mm beside the box, the highest cell within 1 cm is on the box: the same surface.
  const double beside = connectedReach(*maps, Vec3(0.63, -0.008, 0.0), 0.04, 0.3);
  EXPECT_GE(beside, std::hypot(0.029, 0.047));
  EXPECT_LE(beside, std::hypot(0.029, 0.047) + 0.005);
  // Dropping below the table's height takes in everything, out to the search radius.
  EXPECT_NEAR(connectedReach(*maps, Vec3(0.63, 0.02, 0.05), 0.06, 0.05), 0.05, 2e-3);
  EXPECT_EQ(connectedReach(*maps, Vec3(2.0, 2.0, 0.0), 0.04, 0.3), 0.0);
}

TEST(HeightmapSpecTest, SquareAndWorkspace) {
  const HeightmapSpec t = HeightmapSpec::tableWorkspace();
  EXPECT_EQ(t.width_px, 400);
  EXPECT_EQ(t.height_px, 600);
  const HeightmapSpec s = HeightmapSpec::square(Vec3(0.7, 0.1, 0), 224);
  EXPECT_NEAR(s.origin_W.x(), 0.7 - 0.224, 1e-9);
  EXPECT_NEAR(s.origin_W.y(), 0.1 - 0.224, 1e-9);
}

}  // namespace
}  // namespace rfgrasp::vision
