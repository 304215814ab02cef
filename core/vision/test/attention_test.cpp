#include "core/vision/attention.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rfgrasp::vision {
namespace {

using geometry::Mat3;
using geometry::Vec3;

Heightmaps flatMaps(int w, int h, const Vec3& origin = Vec3(0.5, -0.1, 0.0)) {
  Heightmaps m;
  m.origin_W = origin;
  m.width_px = w;
  m.height_px = h;
  m.height_m.assign(static_cast<std::size_t>(w) * h, 0.0f);
  m.rgb.assign(3 * static_cast<std::size_t>(w) * h, 128);
  m.known.assign(static_cast<std::size_t>(w) * h, 1);
  return m;
}

TEST(SquareMaskTest, ElevenCentimetresIs55PixelsASide) {
  const Heightmaps m = flatMaps(224, 224);
  const Vec3 p = m.pixelCenter_W(100, 120);
  const auto mask = squareMask(m, p, 0.11);
  int count = 0, min_c = 1000, max_c = -1, min_r = 1000, max_r = -1;
  for (int r = 0; r < m.height_px; ++r) {
    for (int c = 0; c < m.width_px; ++c) {
      if (!mask[m.index(r, c)]) continue;
      ++count;
      min_c = std::min(min_c, c);
      max_c = std::max(max_c, c);
      min_r = std::min(min_r, r);
      max_r = std::max(max_r, r);
    }
  }
  EXPECT_EQ(count, 55 * 55);
  EXPECT_EQ(min_c, 120 - 27);
  EXPECT_EQ(max_c, 120 + 27);
  EXPECT_EQ(min_r, 100 - 27);
  EXPECT_EQ(max_r, 100 + 27);
}

TEST(SquareMaskTest, ClippedAtTheBorder) {
  const Heightmaps m = flatMaps(50, 50);
  const auto mask = squareMask(m, m.pixelCenter_W(0, 0), 0.11);
  int count = 0;
  for (auto v : mask) count += v;
  EXPECT_EQ(count, 28 * 28);
}

TEST(GaussianKernelTest, PeakAndSigma) {
  const Heightmaps m = flatMaps(101, 101);
  const Vec3 p = m.pixelCenter_W(50, 50);
  Mat3 S = Mat3::Zero();
  S(0, 0) = 0.02 * 0.02;  // sigma_x 2 cm
  S(1, 1) = 0.04 * 0.04;  // sigma_y 4 cm
  S(2, 2) = 1.0;
  const auto k = gaussianKernel(m, p, S, 0.005);
  EXPECT_FLOAT_EQ(k[m.index(50, 50)], 1.0f);
  // One sigma along x is 10 pixels, along y 20 pixels: exp(-1/2).
  EXPECT_NEAR(k[m.index(50, 60)], std::exp(-0.5), 1e-6);
  EXPECT_NEAR(k[m.index(70, 50)], std::exp(-0.5), 1e-6);
  EXPECT_NEAR(k[m.index(50, 40)], k[m.index(50, 60)], 1e-7);
}

TEST(GaussianKernelTest, FloorAppliesToDegenerateCovariances) {
  const Heightmaps m = flatMaps(101, 101);
  const Vec3 p = m.pixelCenter_W(50, 50);
  const auto k = gaussianKernel(m, p, Mat3::Zero(), 0.01);
  EXPECT_NEAR(k[m.index(50, 55)], std::exp(-0.5), 1e-6);  // 5 px = 1 cm = the floor
  Mat3 nan = Mat3::Constant(std::nan(""));
  const auto k2 = gaussianKernel(m, p, nan, 0.01);
  EXPECT_NEAR(k2[m.index(55, 50)], std::exp(-0.5), 1e-6);
}

TEST(GaussianKernelTest, CorrelatedCovarianceIsRotated) {
  const Heightmaps m = flatMaps(101, 101);
  const Vec3 p = m.pixelCenter_W(50, 50);
  Mat3 S = Mat3::Identity() * 1e-6;
  // Long axis along x = y.
  S(0, 0) = S(1, 1) = 0.0005;
  S(0, 1) = S(1, 0) = 0.0004;
  const auto k = gaussianKernel(m, p, S, 0.001);
  EXPECT_GT(k[m.index(60, 60)], k[m.index(40, 60)] * 10);
  EXPECT_NEAR(k[m.index(60, 60)], k[m.index(40, 40)], 1e-6);
}

TEST(ColorAttentionTest, FindsTheTargetColourAndItsCentroid) {
  Heightmaps m = flatMaps(100, 100);
  const Vec3 green(0.1, 0.6, 0.15);
  const auto g8 = encodeLinearRgb(green);
  // A 12 x 10 pixel green patch on a raised block, shaded darker on one half.
  for (int r = 30; r < 40; ++r) {
    for (int c = 60; c < 72; ++c) {
      const std::size_t i = m.index(r, c);
      m.height_m[i] = 0.04f;
      const double shade = c < 66 ? 1.0 : 0.6;
      for (int k = 0; k < 3; ++k) m.rgb[3 * i + k] = static_cast<std::uint8_t>(g8[k] * shade);
    }
  }
  // The same green lying flat on the table does not count (it is the table's print).
  for (int c = 0; c < 5; ++c) {
    for (int k = 0; k < 3; ++k) m.rgb[3 * m.index(0, c) + k] = g8[k];
  }
  // A red block does not count.
  for (int c = 10; c < 20; ++c) {
    const std::size_t i = m.index(80, c);
    m.height_m[i] = 0.04f;
    m.rgb[3 * i] = 200;
    m.rgb[3 * i + 1] = 30;
    m.rgb[3 * i + 2] = 30;
  }
  ColorAttentionOptions o;
  o.min_pixels = 100;
  const ColorAttention a = colorAttention(m, green, o);
  EXPECT_EQ(a.count, 120);
  EXPECT_TRUE(a.found);
  const Vec3 expect = 0.5 * (m.pixelCenter_W(30, 60) + m.pixelCenter_W(39, 71));
  EXPECT_NEAR(a.centroid_W.x(), expect.x(), 1e-9);
  EXPECT_NEAR(a.centroid_W.y(), expect.y(), 1e-9);
  // Spread of a uniform 12-pixel run: (n^2 - 1) / 12 pixels^2.
  EXPECT_NEAR(a.Sigma(0, 0), (144 - 1) / 12.0 * 4e-6, 1e-9);
  o.min_pixels = 121;
  EXPECT_FALSE(colorAttention(m, green, o).found);
}

TEST(ColorAttentionTest, EncodingIsGamma22) {
  const auto e = encodeLinearRgb(Vec3(0.0, 1.0, 0.5));
  EXPECT_EQ(e[0], 0);
  EXPECT_EQ(e[1], 255);
  EXPECT_EQ(e[2], static_cast<int>(std::lround(255 * std::pow(0.5, 1 / 2.2))));
}

}  // namespace
}  // namespace rfgrasp::vision
