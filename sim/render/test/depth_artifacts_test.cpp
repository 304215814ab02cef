#include "sim/render/depth_artifacts.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <optional>

#include "sim/render/renderer.hpp"
#include "sim/render/test/render_test_scene.hpp"

namespace rfgrasp::sim {
namespace {

using testing::box;
using testing::downwardCamera;

using geometry::degToRad;

// A 3 x 3 m plate whose top face passes through the origin with normal R * z.
RenderPrimitive plate(const Eigen::Matrix3d& R, Rgb color, Material material,
                      std::int32_t label = 1) {
  RenderPrimitive p;
  p.shape = Box{Vec3(3.0, 3.0, 0.02)};
  p.T_W_P.linear() = R;
  p.T_W_P.translation() = R * Vec3(0.0, 0.0, -0.01);
  p.color = color;
  p.label = label;
  p.material = material;
  return p;
}

// Ideal options with only what a test switches on.
RenderOptions exactOptions() {
  RenderOptions o;
  o.depth_noise = false;
  o.lighting_variation = false;
  o.color_noise_levels = 0.0;
  o.invalidate_edges = false;
  return o;
}

// The angle between pixel (u, v)'s ray and the normal n_W, deg.
double incidenceDeg(const Pose& T_W_C, const hw::CameraIntrinsics& K, int u, int v,
                    const Vec3& n_W) {
  const Vec3 d_W =
      T_W_C.linear() * Vec3((u - K.cx_px) / K.fx_px, (v - K.cy_px) / K.fy_px, 1.0).normalized();
  return geometry::radToDeg(std::acos(std::abs(d_W.dot(n_W))));
}

class DepthArtifactsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto r = Renderer::create();
    ASSERT_TRUE(r) << r.error().message;
    renderer_.emplace(std::move(*r));
  }
  // Depth errors of a frame of a bright floor plate seen straight down from height h: the true
  // z-depth is h at every pixel.
  std::vector<double> planeErrors(double h, const RenderOptions& opt) {
    renderer_->setScene(std::vector<RenderPrimitive>{
        plate(Eigen::Matrix3d::Identity(), {0.8, 0.8, 0.8}, Material::kPlastic)});
    const auto frame = renderer_->render(downwardCamera(0.0, 0.0, h), K_, opt, rng_);
    std::vector<double> e(frame.depth_m.size());
    for (std::size_t i = 0; i < e.size(); ++i) {
      EXPECT_GT(frame.depth_m[i], 0.0f);
      e[i] = frame.depth_m[i] - h;
    }
    return e;
  }
  // Correlation of the errors of pixels `du` apart along rows.
  [[nodiscard]] double rowCorrelation(const std::vector<double>& e, int du) const {
    const int W = K_.width_px, H = K_.height_px;
    double sab = 0, saa = 0, sbb = 0, sa = 0, sb = 0;
    int n = 0;
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u + du < W; ++u) {
        const double a = e[static_cast<std::size_t>(v * W + u)];
        const double b = e[static_cast<std::size_t>(v * W + u + du)];
        sa += a, sb += b, sab += a * b, saa += a * a, sbb += b * b;
        ++n;
      }
    }
    const double cov = sab / n - (sa / n) * (sb / n);
    return cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  }
  std::optional<Renderer> renderer_;
  hw::CameraIntrinsics K_;  // D415 640x480 defaults (fx 615 px)
  std::mt19937_64 rng_{4321};
};

TEST(DepthArtifactsModelTest, SigmaIsIntelsFormulaAndOffByDefault) {
  // z^2 * subpixel / (f * baseline): 1 m, 0.08 px, 615 px, 55 mm -> 2.365 mm.
  EXPECT_NEAR(stereoDepthSigma_m(1.0, 615.0, 0.055, 0.08), 0.08 / (615.0 * 0.055), 1e-15);
  EXPECT_NEAR(stereoDepthSigma_m(0.5, 615.0, 0.055, 0.08), 0.25 * 0.08 / (615.0 * 0.055), 1e-15);
  const RenderOptions defaults;
  EXPECT_FALSE(defaults.stereo_noise.enabled);
  EXPECT_FALSE(defaults.depth_holes.enabled);
  DepthHoleOptions holes;
  EXPECT_DOUBLE_EQ(holeProbability({0.8f, 1.0f, false}, holes), 0.0);
  EXPECT_DOUBLE_EQ(holeProbability({0.02f, 1.0f, false}, holes), holes.dark_hole_probability);
  EXPECT_NEAR(holeProbability({0.08f, 1.0f, false}, holes), 0.5 * holes.dark_hole_probability,
              1e-6);
  EXPECT_DOUBLE_EQ(holeProbability({0.6f, 1.0f, true}, holes), holes.mirror_hole_probability);
  EXPECT_NEAR(holeProbability({0.6f, static_cast<float>(std::cos(degToRad(40.0))), true}, holes),
              holes.specular_hole_probability, 1e-9);
}

TEST_F(DepthArtifactsTest, NoiseStdFollowsTheStereoFormulaAtTwoDistances) {
  RenderOptions opt = exactOptions();
  opt.stereo_noise.enabled = true;
  for (double h : {0.5, 1.0}) {
    const auto e = planeErrors(h, opt);
    double mean = 0.0;
    for (double x : e) mean += x;
    mean /= static_cast<double>(e.size());
    double var = 0.0;
    for (double x : e) var += (x - mean) * (x - mean);
    const double sigma = std::sqrt(var / static_cast<double>(e.size() - 1));
    const double want = stereoDepthSigma_m(h, K_.fx_px, 0.055, 0.08);
    // About 20000 independent lattice values per frame: the estimate is good to ~1%; the
    // normal table's +-3.5 sigma cut lowers sigma by 0.1%.
    EXPECT_NEAR(sigma, want, 0.03 * want) << "at z = " << h;
    EXPECT_LT(std::abs(mean), 0.05 * want) << "at z = " << h;
  }
}

TEST_F(DepthArtifactsTest, NeighboursShareTheirErrorAndFarPixelsDoNot) {
  RenderOptions opt = exactOptions();
  opt.stereo_noise.enabled = true;
  const auto e = planeErrors(0.7, opt);
  // A 4 px lattice with 80% of the variance: about 0.9 * 0.8 next door, none 16 px away.
  EXPECT_GT(rowCorrelation(e, 1), 0.6);
  EXPECT_GT(rowCorrelation(e, 2), 0.4);
  EXPECT_LT(std::abs(rowCorrelation(e, 16)), 0.05);
  EXPECT_LT(std::abs(rowCorrelation(e, 40)), 0.05);
  // The ideal model's noise is white.
  RenderOptions white = exactOptions();
  white.depth_noise = true;
  EXPECT_LT(std::abs(rowCorrelation(planeErrors(0.7, white), 1)), 0.05);
}

TEST_F(DepthArtifactsTest, ADarkBoxHasHolesAndABrightOneNone) {
  std::vector<RenderPrimitive> prims = {
      box(Vec3(2.0, 2.0, 0.03), Vec3(0.6, 0.0, -0.015), labels::kTable, {0.7, 0.7, 0.7}),
      box(Vec3(0.12, 0.12, 0.08), Vec3(0.6, 0.1, 0.04), 1, {0.02, 0.02, 0.03}),    // black
      box(Vec3(0.12, 0.12, 0.08), Vec3(0.6, -0.1, 0.04), 2, {0.8, 0.75, 0.7}),     // bright
      box(Vec3(0.12, 0.12, 0.08), Vec3(0.75, 0.0, 0.04), 3, {0.08, 0.08, 0.08})};  // grey-black
  renderer_->setScene(prims);
  RenderOptions opt = exactOptions();
  opt.depth_holes.enabled = true;
  std::vector<std::int32_t> labels;
  const Pose T_W_C = downwardCamera(0.65, 0.0, 0.7);
  const auto frame = renderer_->render(T_W_C, K_, opt, rng_, &labels);
  std::array<int, 4> seen{}, holes{};
  int bright_top = 0, bright_top_holes = 0;
  // Whether pixel (u, v)'s ray meets the bright box's top face (z = 0.08) before anything.
  auto onBrightTop = [&](int u, int v) {
    const Vec3 d = T_W_C.linear() * Vec3((u - K_.cx_px) / K_.fx_px, (v - K_.cy_px) / K_.fy_px, 1);
    const Vec3 p = T_W_C.translation() + d * ((0.08 - T_W_C.translation().z()) / d.z());
    return std::abs(p.x() - 0.6) < 0.058 && std::abs(p.y() + 0.1) < 0.058;
  };
  int table_seen = 0, table_holes = 0;
  // Right-hand neighbours on the grey box of holes and of valid pixels, and how many are holes.
  std::array<int, 2> grey_pairs{}, grey_next_hole{};
  const int W = K_.width_px;
  for (std::size_t px = 0; px < labels.size(); ++px) {
    const bool hole = frame.depth_m[px] == 0.0f;
    if (labels[px] == labels::kTable) {
      ++table_seen;
      table_holes += hole ? 1 : 0;
    } else if (labels[px] >= 1 && labels[px] <= 3) {
      ++seen[static_cast<std::size_t>(labels[px])];
      holes[static_cast<std::size_t>(labels[px])] += hole ? 1 : 0;
      const int u = static_cast<int>(px % static_cast<std::size_t>(W));
      const int v = static_cast<int>(px / static_cast<std::size_t>(W));
      if (labels[px] == 2 && onBrightTop(u, v)) {
        ++bright_top;
        bright_top_holes += hole ? 1 : 0;
      }
      if (labels[px] == 3 && static_cast<int>(px % static_cast<std::size_t>(W)) + 1 < W &&
          labels[px + 1] == 3) {
        ++grey_pairs[hole ? 1 : 0];
        grey_next_hole[hole ? 1 : 0] += frame.depth_m[px + 1] == 0.0f ? 1 : 0;
      }
    }
  }
  ASSERT_GT(seen[1], 5000);
  ASSERT_GT(seen[2], 5000);
  ASSERT_GT(seen[3], 5000);
  // Black (albedo 0.02: IR return below 0.04 on its top and sides): the full probability.
  const double p_black = static_cast<double>(holes[1]) / seen[1];
  EXPECT_NEAR(p_black, opt.depth_holes.dark_hole_probability, 0.05);
  // Bright (0.75): none on its top face; its sides, seen past 81 deg, return as little as a
  // dark face does (albedo * cos below 0.12), so they lose some.
  ASSERT_GT(bright_top, 5000);
  EXPECT_EQ(bright_top_holes, 0);
  EXPECT_LT(static_cast<double>(holes[2]) / seen[2], 0.05);
  EXPECT_EQ(table_holes, 0);
  EXPECT_GT(table_seen, 50000);
  // Grey-black (0.08): about half the probability on the top face; fewer than on the black.
  const double p_grey = static_cast<double>(holes[3]) / seen[3];
  EXPECT_GT(p_grey, 0.3);
  EXPECT_LT(p_grey, p_black - 0.1);
  // Holes clump: the neighbour of a hole is far likelier a hole than the neighbour of a valid
  // pixel (about 0.74 against 0.26 for p = 0.5 and the default blobs).
  ASSERT_GT(grey_pairs[0], 1000);
  ASSERT_GT(grey_pairs[1], 1000);
  const double after_hole = static_cast<double>(grey_next_hole[1]) / grey_pairs[1];
  const double after_valid = static_cast<double>(grey_next_hole[0]) / grey_pairs[0];
  EXPECT_GT(after_hole - after_valid, 0.3) << after_hole << " vs " << after_valid;
}

TEST_F(DepthArtifactsTest, MetalLosesDepthAtMirrorAndGrazingAnglesAndPlasticDoesNot) {
  const Rgb steel{0.60, 0.62, 0.65};
  const DepthHoleOptions o;
  RenderOptions opt = exactOptions();
  opt.depth_holes.enabled = true;
  const Pose T_W_C = downwardCamera(0.0, 0.0, 0.6);
  // Holes among the plate's pixels whose incidence lies in [lo, hi) deg.
  auto fraction = [&](const Eigen::Matrix3d& R, Material m, double lo, double hi) {
    renderer_->setScene(std::vector<RenderPrimitive>{plate(R, steel, m)});
    std::vector<std::int32_t> labels;
    const auto frame = renderer_->render(T_W_C, K_, opt, rng_, &labels);
    const Vec3 n_W = R.col(2);
    int n = 0, holes = 0;
    for (int v = 0; v < K_.height_px; ++v) {
      for (int u = 0; u < K_.width_px; ++u) {
        const std::size_t px = static_cast<std::size_t>(v * K_.width_px + u);
        const double a = incidenceDeg(T_W_C, K_, u, v, n_W);
        if (labels[px] != 1 || a < lo || a >= hi) continue;
        ++n;
        holes += frame.depth_m[px] == 0.0f ? 1 : 0;
      }
    }
    EXPECT_GT(n, 3000) << "incidence [" << lo << ", " << hi << ")";
    return static_cast<double>(holes) / std::max(n, 1);
  };
  const Eigen::Matrix3d facing = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(degToRad(68.0), Vec3::UnitX()).matrix();
  // Facing the camera: the centre mirrors the pattern back, the rest shows few holes.
  EXPECT_NEAR(fraction(facing, Material::kMetal, 0.0, 9.0), o.mirror_hole_probability, 0.06);
  EXPECT_NEAR(fraction(facing, Material::kMetal, 13.0, 30.0), o.specular_hole_probability, 0.015);
  EXPECT_EQ(fraction(facing, Material::kPlastic, 0.0, 30.0), 0.0);
  // Tilted away: past 65 deg the pattern glances off (albedo * cos stays above the dark
  // threshold up to 78 deg, so only the specular cause acts).
  EXPECT_NEAR(fraction(tilted, Material::kMetal, 66.0, 78.0), o.grazing_hole_probability, 0.06);
  EXPECT_NEAR(fraction(tilted, Material::kMetal, 45.0, 62.0), o.specular_hole_probability, 0.015);
  EXPECT_EQ(fraction(tilted, Material::kPlastic, 45.0, 78.0), 0.0);
}

TEST(DepthArtifactsThreadsTest, ArtefactsDoNotDependOnTheThreadCount) {
  auto one = Renderer::create(RendererConfig{1});
  auto four = Renderer::create(RendererConfig{4});
  ASSERT_TRUE(one && four);
  const std::vector<RenderPrimitive> prims = {
      plate(Eigen::Matrix3d::Identity(), {0.7, 0.7, 0.7}, Material::kPlastic, labels::kTable),
      box(Vec3(0.1, 0.1, 0.1), Vec3(0.0, 0.0, 0.05), 1, {0.03, 0.03, 0.03})};
  one->setScene(prims);
  four->setScene(prims);
  RenderOptions opt;
  opt.stereo_noise.enabled = true;
  opt.depth_holes.enabled = true;
  std::mt19937_64 r1(7), r2(7);
  const hw::CameraIntrinsics K;
  const auto a = one->render(downwardCamera(0.0, 0.0, 0.6), K, opt, r1);
  const auto b = four->render(downwardCamera(0.0, 0.0, 0.6), K, opt, r2);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.rgb, b.rgb);
}

}  // namespace
}  // namespace rfgrasp::sim
