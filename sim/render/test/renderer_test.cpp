#include "sim/render/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "sim/render/test/render_test_scene.hpp"

namespace rfgrasp::sim {
namespace {

using testing::box;
using testing::downwardCamera;

// Table top (z = 0) as a large slab plus a 20 x 20 x 10 cm box at (0.6, 0, 0.05).
std::vector<RenderPrimitive> boxOnTable() {
  return {box(Vec3(2.0, 2.0, 0.03), Vec3(0.6, 0.0, -0.015), labels::kTable, {0.7, 0.7, 0.7}),
          box(Vec3(0.2, 0.2, 0.1), Vec3(0.6, 0.0, 0.05), 7)};
}

RenderOptions exactOptions() {
  RenderOptions o;
  o.depth_noise = false;
  o.lighting_variation = false;
  o.color_noise_levels = 0.0;
  return o;
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto r = Renderer::create();
    ASSERT_TRUE(r) << r.error().message;
    renderer_.emplace(std::move(*r));
  }
  std::optional<Renderer> renderer_;
  hw::CameraIntrinsics K_;  // D415 640x480 defaults
  std::mt19937_64 rng_{1234};
};

TEST_F(RendererTest, DepthOfAKnownBoxFaceIsExact) {
  renderer_->setScene(boxOnTable());
  std::vector<std::int32_t> labels;
  const auto frame =
      renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, exactOptions(), rng_, &labels);
  ASSERT_EQ(frame.depth_m.size(), 640u * 480u);
  ASSERT_EQ(frame.rgb.size(), 640u * 480u * 3u);
  // The top face is 0.7 m from the camera; it spans +-0.1 m, i.e. +-88 px around the centre.
  int checked = 0;
  for (int v = 240 - 80; v <= 240 + 80; v += 4) {
    for (int u = 320 - 80; u <= 320 + 80; u += 4) {
      const std::size_t px = static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u);
      ASSERT_EQ(labels[px], 7);
      EXPECT_NEAR(frame.depth_m[px], 0.7, 1e-3) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // Outside the box the table, 0.8 m away.
  EXPECT_NEAR(frame.depth_m[10 * 640 + 10], 0.8, 1e-3);
  EXPECT_EQ(labels[10 * 640 + 10], labels::kTable);
}

TEST_F(RendererTest, ObliqueViewOfThePlaneMatchesRayPlaneDepth) {
  renderer_->setScene(boxOnTable());
  // Tilted 30 degrees about the camera's x axis, 0.6 m above the table, off the box.
  Pose T_W_C = downwardCamera(0.2, 0.5, 0.6);
  T_W_C.linear() = T_W_C.linear() *
                   Eigen::AngleAxisd(geometry::degToRad(30.0), Vec3::UnitX()).toRotationMatrix();
  std::vector<std::int32_t> labels;
  RenderOptions opt = exactOptions();
  opt.invalidate_edges = false;
  const auto frame = renderer_->render(T_W_C, K_, opt, rng_, &labels);
  double worst = 0.0;
  int n = 0;
  for (int v = 0; v < 480; v += 3) {
    for (int u = 0; u < 640; u += 3) {
      const std::size_t px = static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u);
      if (labels[px] != labels::kTable) continue;
      const Vec3 d_C((u - K_.cx_px) / K_.fx_px, (v - K_.cy_px) / K_.fy_px, 1.0);
      const Vec3 d_W = T_W_C.linear() * d_C;
      const double z = -T_W_C.translation().z() / d_W.z();  // t with d_C.z = 1 is z-depth
      worst = std::max(worst, std::abs(frame.depth_m[px] - z));
      ++n;
    }
  }
  EXPECT_GT(n, 5000);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(RendererTest, AnalyticSphereAndCylinderDepth) {
  std::vector<RenderPrimitive> prims = boxOnTable();
  RenderPrimitive sphere;
  sphere.shape = Sphere{0.05};
  sphere.T_W_P.translation() = Vec3(0.6, 0.0, 0.3);
  sphere.label = 3;
  prims.push_back(sphere);
  renderer_->setScene(prims);
  std::vector<std::int32_t> labels;
  const auto frame =
      renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, exactOptions(), rng_, &labels);
  // Centre pixel: the sphere's top at 0.35 m, 0.45 m away.
  const std::size_t centre = 240 * 640 + 320;
  EXPECT_EQ(labels[centre], 3);
  EXPECT_NEAR(frame.depth_m[centre], 0.45, 1e-3);

  RenderPrimitive cyl;
  cyl.shape = Cylinder{0.04, 0.2};
  cyl.T_W_P.translation() = Vec3(0.6, 0.0, 0.3);
  cyl.label = 4;
  prims.back() = cyl;
  const UpdateStats stats = renderer_->setScene(prims);
  EXPECT_EQ(stats.reshaped, 1);
  const auto frame2 =
      renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, exactOptions(), rng_, &labels);
  EXPECT_EQ(labels[centre], 4);
  EXPECT_NEAR(frame2.depth_m[centre], 0.8 - 0.4, 1e-3);  // the cap at z = 0.4
}

TEST_F(RendererTest, PixelsOutsideTheRangeAreZero) {
  renderer_->setScene(boxOnTable());
  hw::CameraIntrinsics K = K_;
  K.depth_max_m = 0.75;  // the table (0.8 m) is beyond, the box top (0.7 m) within
  std::vector<std::int32_t> labels;
  auto frame = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K, exactOptions(), rng_, &labels);
  int table = 0, box_valid = 0, box = 0;
  for (std::size_t px = 0; px < labels.size(); ++px) {
    if (labels[px] == labels::kTable) {
      ++table;
      EXPECT_EQ(frame.depth_m[px], 0.0f);
    } else if (labels[px] == 7) {
      ++box;
      box_valid += frame.depth_m[px] > 0.0f;
    }
  }
  EXPECT_GT(table, 10000);
  EXPECT_GT(box_valid, 0.95 * box);
  K = K_;
  K.depth_min_m = 0.72;  // now the box top is too close
  frame = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K, exactOptions(), rng_, &labels);
  EXPECT_EQ(frame.depth_m[240 * 640 + 320], 0.0f);
  EXPECT_NEAR(frame.depth_m[10 * 640 + 10], 0.8, 1e-3);
}

TEST_F(RendererTest, DepthEdgesProduceInvalidPixelsOnTheFarSide) {
  renderer_->setScene(boxOnTable());
  std::vector<std::int32_t> labels;
  RenderOptions opt = exactOptions();
  const auto with_edges = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, opt, rng_, &labels);
  opt.invalidate_edges = false;
  const auto without = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, opt, rng_, &labels);
  int invalid_table = 0, invalid_elsewhere = 0, invalid_without = 0;
  auto isBox = [&](int u, int v) {
    return u >= 0 && v >= 0 && u < 640 && v < 480 &&
           labels[static_cast<std::size_t>(v) * 640 + u] == 7;
  };
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const std::size_t px = static_cast<std::size_t>(v) * 640 + u;
      invalid_without += without.depth_m[px] == 0.0f;
      if (with_edges.depth_m[px] != 0.0f) continue;
      const bool next_to_box =
          isBox(u - 1, v) || isBox(u + 1, v) || isBox(u, v - 1) || isBox(u, v + 1);
      if (labels[px] == labels::kTable && next_to_box) {
        ++invalid_table;
      } else {
        ++invalid_elsewhere;
      }
    }
  }
  // The box's silhouette is ~4 x 176 px; its far (table) side goes invalid, nothing else does.
  EXPECT_GT(invalid_table, 600);
  EXPECT_EQ(invalid_elsewhere, 0);
  EXPECT_EQ(invalid_without, 0);
}

TEST_F(RendererTest, DepthNoiseGrowsWithTheSquareOfTheDistance) {
  renderer_->setScene(boxOnTable());
  RenderOptions opt = exactOptions();
  opt.depth_noise = true;
  opt.depth_noise_c_per_m = 0.002;
  for (double h : {0.8, 1.6}) {
    const auto frame = renderer_->render(downwardCamera(0.6, 0.0, h), K_, opt, rng_);
    const double z = h - 0.1;
    std::vector<double> err;
    for (int v = 240 - 30; v <= 240 + 30; ++v) {
      for (int u = 320 - 30; u <= 320 + 30; ++u)
        err.push_back(frame.depth_m[static_cast<std::size_t>(v) * 640 + u] - z);
    }
    const double mean = std::accumulate(err.begin(), err.end(), 0.0) / err.size();
    double var = 0.0;
    for (double e : err) var += (e - mean) * (e - mean);
    const double sigma = std::sqrt(var / (err.size() - 1));
    EXPECT_NEAR(sigma, 0.002 * z * z, 0.1 * 0.002 * z * z) << "at z = " << z;
    EXPECT_LT(std::abs(mean), 3.0 * sigma / std::sqrt(err.size()) + 1e-5);
  }
}

TEST_F(RendererTest, MovingAnObjectOnlyUpdatesItsTransform) {
  auto prims = boxOnTable();
  UpdateStats s = renderer_->setScene(prims);
  EXPECT_EQ(s.added, 2);
  EXPECT_EQ(s.geometries_built, 2);
  s = renderer_->setScene(prims);
  EXPECT_EQ(s.added + s.moved + s.reshaped + s.removed + s.geometries_built, 0);
  prims[1].T_W_P.translation() = Vec3(0.6, 0.0, 0.25);  // lift the box by 20 cm
  s = renderer_->setScene(prims);
  EXPECT_EQ(s.moved, 1);
  EXPECT_EQ(s.geometries_built, 0);
  const auto frame = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, exactOptions(), rng_);
  EXPECT_NEAR(frame.depth_m[240 * 640 + 320], 0.8 - 0.3, 1e-3);
  // A second box of the same size shares the geometry.
  prims.push_back(box(Vec3(0.2, 0.2, 0.1), Vec3(0.2, 0.3, 0.05), 8));
  s = renderer_->setScene(prims);
  EXPECT_EQ(s.added, 1);
  EXPECT_EQ(s.geometries_built, 0);
  EXPECT_EQ(renderer_->instanceCount(), 3);
}

TEST_F(RendererTest, ExtraGeometryIsDrawnAndRemoved) {
  renderer_->setScene(boxOnTable());
  RenderPrimitive finger;
  finger.shape = Capsule{0.02, 0.1};
  finger.T_W_P.translation() = Vec3(0.6, 0.0, 0.4);
  finger.label = labels::kExtraBase;
  renderer_->setExtras(std::vector<RenderPrimitive>{finger});
  std::vector<std::int32_t> labels;
  auto frame = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, exactOptions(), rng_, &labels);
  EXPECT_EQ(labels[240 * 640 + 320], labels::kExtraBase);
  EXPECT_NEAR(frame.depth_m[240 * 640 + 320], 0.8 - (0.4 + 0.05 + 0.02), 1e-3);
  EXPECT_GT(countLabel(labels, labels::kExtraBase), 100);
  renderer_->setExtras({});
  frame = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, exactOptions(), rng_, &labels);
  EXPECT_EQ(countLabel(labels, labels::kExtraBase), 0);
  EXPECT_EQ(renderer_->instanceCount(), 2);
}

double meanColor(const hw::RgbdFrame& f, int channel) {
  double sum = 0.0;
  for (int v = 200; v < 280; ++v) {
    for (int u = 280; u < 360; ++u)
      sum += f.rgb[(static_cast<std::size_t>(v) * 640 + u) * 3 + channel];
  }
  return sum / (80.0 * 80.0);
}

TEST_F(RendererTest, LightingVariesPerFrameUnlessSwitchedOff) {
  renderer_->setScene(boxOnTable());
  RenderOptions opt = exactOptions();
  const auto a = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, opt, rng_);
  const auto b = renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, opt, rng_);
  EXPECT_EQ(a.rgb, b.rgb);
  opt.lighting_variation = true;
  std::vector<double> reds;
  for (int i = 0; i < 6; ++i)
    reds.push_back(meanColor(renderer_->render(downwardCamera(0.6, 0.0, 0.8), K_, opt, rng_), 0));
  const auto [lo, hi] = std::minmax_element(reds.begin(), reds.end());
  EXPECT_GT(*hi - *lo, 15.0);  // 8-bit levels of the red box's red channel
}

TEST_F(RendererTest, LambertShadingDependsOnTheFaceOrientation) {
  renderer_->setScene(boxOnTable());
  RenderOptions opt = exactOptions();
  // From the side and above: the box's top and its -x side face differ in brightness.
  Pose T_W_C = downwardCamera(0.2, 0.0, 0.5);
  T_W_C.linear() = T_W_C.linear() *
                   Eigen::AngleAxisd(geometry::degToRad(40.0), Vec3::UnitX()).toRotationMatrix();
  std::vector<std::int32_t> labels;
  const auto f = renderer_->render(T_W_C, K_, opt, rng_, &labels);
  // Find box pixels and split them by depth gradient sign is overkill: compare the brightest and
  // darkest box pixels instead.
  int lo = 255, hi = 0;
  for (std::size_t px = 0; px < labels.size(); ++px) {
    if (labels[px] != 7) continue;
    lo = std::min(lo, static_cast<int>(f.rgb[3 * px]));
    hi = std::max(hi, static_cast<int>(f.rgb[3 * px]));
  }
  EXPECT_GT(hi - lo, 20);
}

TEST(RendererThreadsTest, OutputDoesNotDependOnTheThreadCount) {
  auto one = Renderer::create(RendererConfig{1});
  auto two = Renderer::create(RendererConfig{2});
  ASSERT_TRUE(one && two);
  one->setScene(boxOnTable());
  two->setScene(boxOnTable());
  RenderOptions opt;  // everything random on
  std::mt19937_64 r1(99), r2(99);
  const hw::CameraIntrinsics K;
  const auto a = one->render(downwardCamera(0.6, 0.0, 0.8), K, opt, r1);
  const auto b = two->render(downwardCamera(0.6, 0.0, 0.8), K, opt, r2);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.depth_m, b.depth_m);
}

TEST(TopDownViewTest, SeesTheWholeTable) {
  Scene scene;
  const View view = topDownView(scene.table);
  const Pose T_C_W = view.T_W_C.inverse();
  for (double x : {scene.table.x_min_m, scene.table.x_max_m}) {
    for (double y : {scene.table.y_min_m, scene.table.y_max_m}) {
      const Vec3 p = T_C_W * Vec3(x, y, 0.0);
      const double u = view.K.fx_px * p.x() / p.z() + view.K.cx_px;
      const double v = view.K.fy_px * p.y() / p.z() + view.K.cy_px;
      EXPECT_GT(u, 0);
      EXPECT_LT(u, view.K.width_px);
      EXPECT_GT(v, 0);
      EXPECT_LT(v, view.K.height_px);
    }
  }
  auto r = Renderer::create();
  ASSERT_TRUE(r);
  r->setScene(scenePrimitives(scene));
  std::mt19937_64 rng(3);
  std::vector<std::int32_t> labels;
  const auto frame = r->render(view.T_W_C, view.K, RenderOptions{}, rng, &labels);
  // The table's area in pixels: 0.8 x 1.2 m at f / 1.6 px per metre.
  const double ppm = view.K.fx_px / 1.6;
  EXPECT_NEAR(countLabel(labels, labels::kTable), 0.8 * 1.2 * ppm * ppm, 0.01 * 0.96 * ppm * ppm);
  EXPECT_GT(countLabel(labels, labels::kFloor), 1000);
  EXPECT_EQ(frame.depth_m.size(), static_cast<std::size_t>(view.K.width_px * view.K.height_px));
}

}  // namespace
}  // namespace rfgrasp::sim
