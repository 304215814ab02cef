#include "core/belief/observation_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <unsupported/Eigen/AutoDiff>
#include <vector>

namespace rfgrasp::belief {
namespace {

using geometry::Mat3;
using geometry::Pose;
using geometry::Vec3;

// A camera at `eye` looking along +x of the world (optical z = world x, x = -y, y = -z).
Pose cameraLookingAlongX(const Vec3& eye) {
  Pose T = Pose::Identity();
  Mat3 R;
  R.col(0) = Vec3(0, -1, 0);
  R.col(1) = Vec3(0, 0, -1);
  R.col(2) = Vec3(1, 0, 0);
  T.linear() = R;
  T.translation() = eye;
  return T;
}

// Occluder: an infinite wall x = wall_x; every ray that crosses it is blocked there.
class WallOcclusion final : public OcclusionQuery {
 public:
  explicit WallOcclusion(double wall_x) : wall_x_(wall_x) {}
  double firstOccupiedRange(const Vec3& o, const Vec3& d, double max_range_m) const override {
    if (std::abs(d.x()) < 1e-12) return kNoHit;
    const double t = (wall_x_ - o.x()) / d.x();
    return (t >= 0.0 && t <= max_range_m) ? t : kNoHit;
  }

 private:
  double wall_x_;
};

// Occluder: one solid axis-aligned box.
class BoxOcclusion final : public OcclusionQuery {
 public:
  BoxOcclusion(const Vec3& lo, const Vec3& hi) : lo_(lo), hi_(hi) {}
  double firstOccupiedRange(const Vec3& o, const Vec3& d, double max_range_m) const override {
    double t0 = 0.0, t1 = max_range_m;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-15) {
        if (o[i] < lo_[i] || o[i] > hi_[i]) return kNoHit;
        continue;
      }
      double a = (lo_[i] - o[i]) / d[i], b = (hi_[i] - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) return kNoHit;
    }
    return t0;
  }

 private:
  Vec3 lo_, hi_;
};

Frustum defaultFrustum() {
  auto f = Frustum::fromIntrinsics(hw::CameraIntrinsics{}, 1.5);
  EXPECT_TRUE(f.has_value());
  return *f;
}

TEST(FrustumTest, FromIntrinsicsUsesImageEdges) {
  hw::CameraIntrinsics in;
  const Frustum f = defaultFrustum();
  EXPECT_DOUBLE_EQ(f.tan_left, (in.cx_px + 0.5) / in.fx_px);
  EXPECT_DOUBLE_EQ(f.tan_right, (in.width_px - 0.5 - in.cx_px) / in.fx_px);
  EXPECT_DOUBLE_EQ(f.near_m, in.depth_min_m);
  EXPECT_DOUBLE_EQ(f.far_m, 1.5);
}

TEST(FrustumTest, RejectsBadIntrinsics) {
  hw::CameraIntrinsics in;
  in.fx_px = 0.0;
  auto f = Frustum::fromIntrinsics(in);
  ASSERT_FALSE(f.has_value());
  EXPECT_EQ(f.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(f.error().message.find("focal"), std::string::npos) << f.error().message;
  in = {};
  in.depth_max_m = in.depth_min_m;
  f = Frustum::fromIntrinsics(in);
  ASSERT_FALSE(f.has_value());
  EXPECT_NE(f.error().message.find("depth range"), std::string::npos) << f.error().message;
}

TEST(FrustumTest, SignedDistanceOnAxisIsDistanceToNearestPlane) {
  const Frustum f = defaultFrustum();
  const double z = 0.5;
  const double side =
      z * std::min({f.tan_left, f.tan_right, f.tan_top, f.tan_bottom}) /
      std::sqrt(1.0 + std::pow(std::min({f.tan_left, f.tan_right, f.tan_top, f.tan_bottom}), 2));
  const double expected = -std::min({side, z - f.near_m, f.far_m - z});
  EXPECT_NEAR(frustumSignedDistance<double>(f, Vec3(0, 0, z)), expected, 1e-12);
  // Beyond the far plane, behind the camera and off to the side: positive.
  EXPECT_NEAR(frustumSignedDistance<double>(f, Vec3(0, 0, 1.7)), 0.2, 1e-12);
  EXPECT_GT(frustumSignedDistance<double>(f, Vec3(0, 0, -0.3)), 0.0);
  EXPECT_GT(frustumSignedDistance<double>(f, Vec3(1.0, 0, 0.5)), 0.0);
}

TEST(GateTest, SigmoidValues) {
  EXPECT_DOUBLE_EQ(visibilityGate(0.0, 100.0), 0.5);
  EXPECT_NEAR(visibilityGate(0.02, 100.0), 1.0 / (1.0 + std::exp(2.0)), 1e-15);
  EXPECT_NEAR(visibilityGate(-0.02, 100.0), 1.0 / (1.0 + std::exp(-2.0)), 1e-15);
  EXPECT_FALSE(std::isnan(visibilityGate(1e6, 100.0)));
  EXPECT_NEAR(visibilityGate(-1e6, 100.0), 1.0, 1e-15);
}

TEST(EkfTest, FullUpdateEqualsInformationForm) {
  Mat3 Sigma;
  Sigma << 0.04, 0.01, 0.0, 0.01, 0.03, 0.005, 0.0, 0.005, 0.02;
  ObservationModel model;
  model.sigma_obs_m = 0.05;
  const Mat3 R = Mat3::Identity() * 0.0025;
  const Mat3 expected = (Sigma.inverse() + R.inverse()).inverse();
  const Mat3 got = ekfCovarianceUpdate<double>(Sigma, 1.0, model);
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((ekfCovarianceUpdate<double>(Sigma, 0.0, model) - Sigma).cwiseAbs().maxCoeff(), 1e-15);
  double previous = Sigma.trace();
  for (double delta = 0.1; delta <= 1.0; delta += 0.1) {
    const double t = ekfCovarianceUpdate<double>(Sigma, delta, model).trace();
    EXPECT_LT(t, previous);
    previous = t;
  }
}

TEST(EkfTest, ProcessNoiseGrowsUnobservedRegion) {
  ObservationModel model;
  model.process_noise_m2 = 1e-4;
  const Mat3 Sigma = Mat3::Identity() * 0.01;
  EXPECT_NEAR(ekfCovarianceUpdate<double>(Sigma, 0.0, model).trace(), 0.0303, 1e-12);
}

TEST(ObserveRegionTest, ShrinksOnlyWhenInView) {
  const Frustum f = defaultFrustum();
  ObservationModel model;
  GaussianRegion region;
  region.mean_W = Vec3(0.8, 0.0, 0.1);
  region.Sigma = Mat3::Identity() * 0.01;
  const double before = region.trace();

  // In front of the camera, no occluder: a near-full update.
  const Pose T_front = cameraLookingAlongX(Vec3(0.2, 0.0, 0.1));
  const auto seen = observeRegion(region, T_front, f, model, nullptr);
  EXPECT_LT(seen.signed_distance_m, -0.05);
  EXPECT_GT(seen.delta, 0.99);
  EXPECT_LT(seen.Sigma.trace(), 0.1 * before);

  // Camera turned away (region behind it).
  const Pose T_back = cameraLookingAlongX(Vec3(1.2, 0.0, 0.1));
  const auto behind = observeRegion(region, T_back, f, model, nullptr);
  EXPECT_GT(behind.signed_distance_m, 0.1);
  EXPECT_LT(behind.delta, 1e-4);
  EXPECT_GT(behind.Sigma.trace(), 0.999 * before);

  // In the frustum but behind a wall at x = 0.6: truncated by the occluder.
  const WallOcclusion wall(0.6);
  const auto occluded = observeRegion(region, T_front, f, model, &wall);
  // An endless wall: no sideways way out, so sd_O is the search cap (0.2 m behind the wall).
  EXPECT_NEAR(occluded.signed_distance_m, model.shadow.max_offset_m, 1e-9);
  belief::ObservationModel no_search = model;
  no_search.shadow.enabled = false;
  EXPECT_NEAR(observeRegion(region, T_front, f, no_search, &wall).signed_distance_m, 0.2, 1e-9);
  EXPECT_GT(occluded.Sigma.trace(), 0.999 * before);

  // A wall beyond the point does not hide it.
  const WallOcclusion far_wall(0.9);
  EXPECT_LT(observeRegion(region, T_front, f, model, &far_wall).Sigma.trace(), 0.1 * before);

  const std::vector<GaussianRegion> regions{region, region};
  const auto updated = observeRegions(regions, T_front, f, model, &wall);
  ASSERT_EQ(updated.size(), 2u);
  EXPECT_EQ(updated[0].mean_W, region.mean_W);
}

TEST(ShadowTest, SignedDistanceIsContinuousAcrossTheShadowEdge) {
  // Eye at the origin looking along +x; a box occluder x in [0.5, 0.6], y in [-0.1, 0.1] (all
  // z); points at x = 1.0 behind it. The shadow edge at x = 1.0 is at y = 0.1 * 1.0 / 0.5 = 0.2.
  const BoxOcclusion box(Vec3(0.5, -0.1, -10.0), Vec3(0.6, 0.1, 10.0));
  const Vec3 eye(0.0, 0.0, 0.0);
  const ShadowSearch search;
  // Deep inside: capped at the search limit; just inside: small and positive; just outside:
  // small and negative; far outside: −cap.
  EXPECT_NEAR(shadowSignedDistance(eye, Vec3(1.0, 0.0, 0.0), &box, search), 0.1, 1e-9);
  const double in = shadowSignedDistance(eye, Vec3(1.0, 0.19, 0.0), &box, search);
  const double out = shadowSignedDistance(eye, Vec3(1.0, 0.21, 0.0), &box, search);
  EXPECT_GT(in, 0.0);
  EXPECT_LT(in, 0.012);
  EXPECT_LT(out, 0.0);
  EXPECT_GT(out, -0.012);
  EXPECT_NEAR(shadowSignedDistance(eye, Vec3(1.0, 0.5, 0.0), &box, search), -0.1, 1e-9);
  // Monotone across the edge, along y.
  double previous = 1.0;
  for (double y = 0.10; y <= 0.30; y += 0.01) {
    const double sd = shadowSignedDistance(eye, Vec3(1.0, y, 0.0), &box, search);
    EXPECT_LE(sd, previous + 1e-3) << y;
    previous = sd;
  }
  EXPECT_EQ(shadowSignedDistance(eye, Vec3(1.0, 0.0, 0.0), nullptr, search),
            -std::numeric_limits<double>::infinity());
}

TEST(ObserveRegionTest, AutoDiffGradientMatchesFiniteDifference) {
  // d tr(Σ⁺) / d(camera position) through the templates, against central differences.
  using AD = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  const Frustum f = defaultFrustum();
  ObservationModel model;
  model.sigmoid_slope_per_m = 20.0;
  const Mat3 Sigma = Mat3::Identity() * 0.01;
  const Vec3 mean_W(0.8, 0.25, 0.1);  // near the right edge of the view
  const Pose T0 = cameraLookingAlongX(Vec3(0.2, 0.0, 0.1));
  auto traceAt = [&](const Vec3T<AD>& eye) {
    const Vec3T<AD> x_C = T0.linear().transpose().cast<AD>() * (mean_W.cast<AD>() - eye);
    const AD sd = frustumSignedDistance<AD>(f, x_C);
    const AD delta = visibilityGate<AD>(sd, model.sigmoid_slope_per_m);
    return ekfCovarianceUpdate<AD>(Sigma.cast<AD>(), delta, model).trace();
  };
  Vec3T<AD> eye;
  for (int i = 0; i < 3; ++i) eye(i) = AD(T0.translation()(i), 3, i);
  const AD t = traceAt(eye);
  for (int i = 0; i < 3; ++i) {
    const double h = 1e-6;
    Vec3T<AD> plus = eye, minus = eye;
    plus(i).value() += h;
    minus(i).value() -= h;
    const double fd = (traceAt(plus).value() - traceAt(minus).value()) / (2 * h);
    EXPECT_NEAR(t.derivatives()(i), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "axis " << i;
  }
  EXPECT_GT(t.derivatives().norm(), 1e-6);  // the gate is not flat here
}

TEST(SlopeScheduleTest, TriplesUntilCloseToStep) {
  const std::vector<double> sds{0.05, -0.05};
  // 1 / (1 + exp(a * 0.05)) < 0.1 needs a > 43.9: 1, 3, 9, 27, 81.
  EXPECT_DOUBLE_EQ(chooseSigmoidSlope(sds), 81.0);
  EXPECT_DOUBLE_EQ(chooseSigmoidSlope(sds, 1.0, 3.0, 2), 9.0);
  EXPECT_DOUBLE_EQ(chooseSigmoidSlope(std::vector<double>{}), 1.0);
}

TEST(WeightedTraceTest, SumsWeightedTraces) {
  GaussianRegion a, b;
  a.Sigma = Mat3::Identity() * 0.01;
  b.Sigma = Mat3::Identity() * 0.02;
  const std::vector<GaussianRegion> regions{a, b};
  const std::vector<double> w{10.0, 1.0};
  EXPECT_NEAR(weightedTrace(regions, w), 10 * 0.03 + 0.06, 1e-15);
}

}  // namespace
}  // namespace rfgrasp::belief
