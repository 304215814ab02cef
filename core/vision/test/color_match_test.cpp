// One definition of the target's colour: the engine's pixel count and centroid and the policy's
// attention mask agree on every pixel.
#include "core/vision/color_match.hpp"

#include <gtest/gtest.h>

#include "core/vision/attention.hpp"

namespace rfgrasp::vision {
namespace {

using geometry::Vec3;

const Vec3 kGreen(0.12, 0.62, 0.2);  // the Table I target's colour (linear RGB)

// A 4 x 2 frame, 1 m in front of an identity camera: its pixels' colours in order.
hw::RgbdFrame frameOf(const std::vector<std::array<std::uint8_t, 3>>& colours) {
  hw::RgbdFrame f;
  f.intrinsics.width_px = 4;
  f.intrinsics.height_px = 2;
  f.intrinsics.fx_px = f.intrinsics.fy_px = 1.0;
  f.intrinsics.cx_px = 1.5;
  f.intrinsics.cy_px = 0.5;
  for (const auto& c : colours) f.rgb.insert(f.rgb.end(), c.begin(), c.end());
  f.depth_m.assign(8, 1.0f);
  return f;
}

TEST(ColorMatchTest, TheTargetsEncodedColourMatchesAtAnyBrightnessAboveTheFloor) {
  const ColorMatch match(kGreen);
  const auto g = encodeLinearRgb(kGreen);
  EXPECT_TRUE(match(g[0], g[1], g[2]));
  // Half as bright: the same chromaticity.
  EXPECT_TRUE(match(g[0] / 2, g[1] / 2, g[2] / 2));
  // Too dark to tell: r + g + b under 40.
  EXPECT_FALSE(match(3, 20, 5));
  EXPECT_FALSE(match(200, 30, 25));    // red
  EXPECT_FALSE(match(128, 128, 128));  // grey
}

TEST(ColorMatchTest, CountAndCentroidTakeExactlyTheMatchingPixels) {
  const auto g = encodeLinearRgb(kGreen);
  const std::array<std::uint8_t, 3> red{200, 30, 25};
  // Green at pixels (u, v) = (0, 0) and (3, 1); one without depth at (1, 0).
  hw::RgbdFrame f = frameOf({g, g, red, red, red, red, red, g});
  f.depth_m[1] = 0.0f;
  EXPECT_EQ(countColorPixels(f, kGreen), 3);
  const auto c = colorCentroid(f, kGreen);
  ASSERT_TRUE(c);
  // (0, 0) back-projects to (-1.5, -0.5, 1), (3, 1) to (1.5, 0.5, 1): their mean.
  EXPECT_NEAR((*c - Vec3(0.0, 0.0, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(colorCentroid(frameOf({red, red, red, red, red, red, red, red}), kGreen));
}

TEST(ColorMatchTest, InABoxCountsWhatLiesInItAndWhatIsTooCloseToRangeInIt) {
  const auto g = encodeLinearRgb(kGreen);
  const std::array<std::uint8_t, 3> red{200, 30, 25};
  // Green everywhere but (2, 0); depths: (0, 0) at 0.3 m, (1, 0) at 1 m, (3, 0) none (too close),
  // the lower row at 0.3 m except (3, 1) at 1 m.
  hw::RgbdFrame f = frameOf({g, g, red, g, g, g, g, g});
  f.intrinsics.depth_min_m = 0.2;
  f.depth_m = {0.3f, 1.0f, 0.3f, 0.0f, 0.3f, 0.3f, 0.3f, 1.0f};
  // The box: 0.1..0.5 m ahead of the camera, wide enough for every ray there (the camera's
  // frame is the world's, the box's frame 0.1 m along z).
  geometry::Pose T_W_B = geometry::Pose::Identity();
  T_W_B.translation() = Vec3(0.0, 0.0, 0.1);
  const geometry::Aabb box{{-1.0, -1.0, 0.0}, {1.0, 1.0, 0.4}};
  // In it: (0, 0) and the lower row's three at 0.3 m, and (3, 0), whose ray meets the box
  // within the 0.2 m the camera cannot range. Not: (1, 0) and (3, 1) beyond it, (2, 0) red.
  EXPECT_EQ(countColorPixelsIn(f, kGreen, T_W_B, box), 5);
  // A box beyond what is too close to range: the pixel without depth is not in it.
  const geometry::Aabb far{{-1.0, -1.0, 0.15}, {1.0, 1.0, 0.4}};
  EXPECT_EQ(countColorPixelsIn(f, kGreen, T_W_B, far), 4);
}

TEST(ColorMatchTest, TheAttentionMaskIsTheSameMatch) {
  Heightmaps m;
  m.width_px = 16;
  m.height_px = 16;
  m.resolution_m = 0.01;
  const std::size_t n = 256;
  m.height_m.assign(n, 0.05f);
  m.rgb.resize(3 * n);
  const ColorMatch match(kGreen);
  int expected = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Every shade along a sweep through green and its neighbours.
    const auto r = static_cast<std::uint8_t>((i * 7) % 256);
    const auto g = static_cast<std::uint8_t>(100 + (i * 3) % 156);
    const auto b = static_cast<std::uint8_t>((i * 11) % 120);
    m.rgb[3 * i] = r;
    m.rgb[3 * i + 1] = g;
    m.rgb[3 * i + 2] = b;
    expected += match(r, g, b) ? 1 : 0;
  }
  ColorAttentionOptions o;
  o.min_pixels = 1;
  const ColorAttention a = colorAttention(m, kGreen, o);
  EXPECT_GT(expected, 0);
  EXPECT_LT(expected, static_cast<int>(n));
  EXPECT_EQ(a.count, expected);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(a.mask[i] == 1, match(m.rgb[3 * i], m.rgb[3 * i + 1], m.rgb[3 * i + 2])) << i;
  }
}

}  // namespace
}  // namespace rfgrasp::vision
