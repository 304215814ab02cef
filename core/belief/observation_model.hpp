#pragma once
// Observation model and EKF covariance update of the occluded regions (paper §IV; Kahn et al.,
// ICRA 2015, as summarised in reference/gbsp-notes.md).
//
// Region m is a Gaussian (x^m, Σ^m) whose mean stays fixed. Observing it from a camera pose
// T_W_C gives z = x^m + v, v ~ N(0, R), R = σ_obs² I, but only to the extent that x^m lies in
// the visible volume: the camera frustum truncated by the occluders. With x_C = T_W_C⁻¹ x^m:
//
//   frustum part   sd_F(x_C) = max_i ( n_i · x_C − b_i )               over the six half-spaces
//                  left/right/top/bottom side planes through the optical centre (unit outward
//                  normals n_i, b_i = 0), near (−z + near) and far (z − far);
//   occluder part  sd_O: how far x^m lies inside the occluders' shadow (> 0) or outside it
//                  (< 0). With r_hit the range of the first occupied voxel on the ray from the
//                  camera to x^m (OcclusionQuery), a shadowed point gets
//                  sd_O = min(‖x_C‖ − r_hit, s⁺), s⁺ the smallest sideways offset of x^m (searched
//                  in 8 directions across the ray, refined by bisection) that leaves the shadow;
//                  an unshadowed point gets sd_O = −min(s⁻, s_max), s⁻ the smallest offset that
//                  enters one. So sd_O is continuous across the shadow's boundary, and the
//                  planner's cost has a gradient that leads the camera around an occluder (the
//                  distance to Kahn's truncated frustum, approximated with ray queries). With the
//                  search off, sd_O = ‖x_C‖ − r_hit behind an occluder and −∞ elsewhere;
//   signed dist.   sd = max(sd_F, sd_O)          (< 0 inside the visible volume, > 0 outside);
//   gate           δ = 1 − sigmoid(a · sd) = 1 / (1 + exp(a · sd))      (δ → 1 visible, → 0 not);
//   EKF step       Σ⁻ = Σ + Q,  K = Σ⁻ (Σ⁻ + R)⁻¹,  Σ⁺ = Σ⁻ − δ K Σ⁻.
//
// δ makes the effective noise grow smoothly with sd: at δ = 1 the step is the full Kalman
// update (Σ⁺ = (Σ⁻⁻¹ + R⁻¹)⁻¹), at δ = 0 nothing is learnt. Σ⁺ is symmetric (K Σ⁻ =
// Σ⁻ (Σ⁻ + R)⁻¹ Σ⁻) and tr(Σ⁺) decreases monotonically in δ, so the planner's cost
// Σ_m β^m tr(Σ^m) (paper Eq. 1) is differentiable in the camera pose wherever sd is (sd_O treats
// r_hit as locally constant, as Kahn does). The templates below accept any Eigen scalar
// (double, Eigen::AutoDiffScalar, ...), so a planner can differentiate them.

#include <Eigen/Dense>
#include <cmath>
#include <span>

#include "core/belief/gaussian_region.hpp"
#include "core/belief/occlusion_query.hpp"
#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::belief {

/// The camera's view volume in its optical frame (z forward, x right, y down), as the tangents
/// of the four side planes' half-angles and the near/far depths.
struct Frustum {
  double tan_left = 0.52;    ///< the left side plane is x = −tan_left · z
  double tan_right = 0.52;   ///< x = tan_right · z
  double tan_top = 0.39;     ///< y = −tan_top · z (y points down)
  double tan_bottom = 0.39;  ///< y = tan_bottom · z
  double near_m = 0.16;
  double far_m = 1.5;

  /// The frustum of a pinhole camera whose pixel (u, v) sees direction ((u − cx)/fx, (v − cy)/fy,
  /// 1), the image spanning u ∈ [−0.5, width − 0.5]; near/far from the depth range, far capped at
  /// far_cap_m (the range the map integrates, usually shorter than the sensor's).
  static Expected<Frustum> fromIntrinsics(const hw::CameraIntrinsics& intrinsics,
                                          double far_cap_m = 1.5);
};

/// The sideways search of sd_O (see the model above).
struct ShadowSearch {
  bool enabled = true;
  double max_offset_m = 0.10;  ///< s_max: offsets searched up to this (δ saturates beyond)
  int directions = 8;          ///< across the ray, evenly spaced
  int bisections = 5;          ///< refinement of the first offset that changes the answer
};

/// Parameters of the observation model above.
struct ObservationModel {
  double sigma_obs_m = 0.02;           ///< σ_obs: R = σ_obs² I for a fully visible region
  double sigmoid_slope_per_m = 100.0;  ///< a, in 1/m: δ = 0.12 at 2 cm outside, 0.88 at 2 cm in
  double process_noise_m2 = 0.0;       ///< Q = q I, added before each update (0: static world)
  ShadowSearch shadow;

  [[nodiscard]] Expected<void> validate() const;
};

template <typename Scalar>
using Vec3T = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Mat3T = Eigen::Matrix<Scalar, 3, 3>;

/// sd_F: signed distance of x_C (camera frame) outside the frustum, the largest signed distance
/// to its six planes. Exact distance to the nearest plane inside; a lower bound outside.
template <typename Scalar>
Scalar frustumSignedDistance(const Frustum& f, const Vec3T<Scalar>& x_C) {
  using std::max;
  using std::sqrt;
  const Scalar& x = x_C.x();
  const Scalar& y = x_C.y();
  const Scalar& z = x_C.z();
  Scalar sd = -(x + f.tan_left * z) / std::sqrt(1.0 + f.tan_left * f.tan_left);
  sd = max(sd, Scalar((x - f.tan_right * z) / std::sqrt(1.0 + f.tan_right * f.tan_right)));
  sd = max(sd, Scalar(-(y + f.tan_top * z) / std::sqrt(1.0 + f.tan_top * f.tan_top)));
  sd = max(sd, Scalar((y - f.tan_bottom * z) / std::sqrt(1.0 + f.tan_bottom * f.tan_bottom)));
  sd = max(sd, Scalar(f.near_m - z));
  sd = max(sd, Scalar(z - f.far_m));
  return sd;
}

/// sd = max(sd_F, ‖x_C‖ − r_hit): the frustum truncated by the first occupied voxel along the
/// camera ray through x_C, at range r_hit (OcclusionQuery::kNoHit for none).
template <typename Scalar>
Scalar truncatedSignedDistance(const Frustum& f, const Vec3T<Scalar>& x_C, double r_hit) {
  using std::max;
  Scalar sd = frustumSignedDistance(f, x_C);
  if (std::isfinite(r_hit)) sd = max(sd, Scalar(x_C.norm() - r_hit));
  return sd;
}

/// δ = 1 − sigmoid(a · sd) = 1 / (1 + exp(a · sd)), computed without overflow.
template <typename Scalar>
Scalar visibilityGate(const Scalar& sd, double slope_per_m) {
  using std::exp;
  const Scalar t = slope_per_m * sd;
  if (t > Scalar(0)) {
    const Scalar e = exp(-t);
    return e / (Scalar(1) + e);
  }
  return Scalar(1) / (Scalar(1) + exp(t));
}

/// Σ⁺ = Σ⁻ − δ K Σ⁻ with Σ⁻ = Σ + Q and K = Σ⁻ (Σ⁻ + R)⁻¹; the result is symmetrised.
template <typename Scalar>
Mat3T<Scalar> ekfCovarianceUpdate(const Mat3T<Scalar>& Sigma, const Scalar& delta,
                                  const ObservationModel& model) {
  Mat3T<Scalar> prior = Sigma;
  for (int i = 0; i < 3; ++i) prior(i, i) += Scalar(model.process_noise_m2);
  Mat3T<Scalar> S = prior;
  const double r = model.sigma_obs_m * model.sigma_obs_m;
  for (int i = 0; i < 3; ++i) S(i, i) += Scalar(r);
  // K Σ⁻ = Σ⁻ S⁻¹ Σ⁻; S is SPD, so solve instead of inverting.
  const Mat3T<Scalar> KSigma = prior * S.ldlt().solve(prior);
  Mat3T<Scalar> post = prior - delta * KSigma;
  return Scalar(0.5) * (post + post.transpose());
}

/// The point x_W in the camera frame of T_W_C.
inline geometry::Vec3 toCamera(const geometry::Pose& T_W_C, const geometry::Vec3& x_W) {
  return T_W_C.inverse(Eigen::Isometry) * x_W;
}

/// sd_O of x_W seen from the camera centre `eye_W` (−∞ when `occlusion` is null, or when the
/// search is off and nothing blocks the ray).
double shadowSignedDistance(const geometry::Vec3& eye_W, const geometry::Vec3& x_W,
                            const OcclusionQuery* occlusion, const ShadowSearch& search);

/// sd = max(sd_F, sd_O) of a world point for a camera pose; `occlusion` may be null (no
/// occluders).
double visibilitySignedDistance(const Frustum& frustum, const geometry::Pose& T_W_C,
                                const geometry::Vec3& x_W, const OcclusionQuery* occlusion,
                                const ShadowSearch& search = {});

/// One observation of a region from T_W_C: the gate δ and the updated covariance.
struct RegionObservation {
  double signed_distance_m = 0.0;
  double delta = 0.0;
  geometry::Mat3 Sigma = geometry::Mat3::Identity();
};
RegionObservation observeRegion(const GaussianRegion& region, const geometry::Pose& T_W_C,
                                const Frustum& frustum, const ObservationModel& model,
                                const OcclusionQuery* occlusion);

/// Every region observed once from T_W_C (means unchanged, covariances updated).
std::vector<GaussianRegion> observeRegions(std::span<const GaussianRegion> regions,
                                           const geometry::Pose& T_W_C, const Frustum& frustum,
                                           const ObservationModel& model,
                                           const OcclusionQuery* occlusion);

/// Kahn's slope schedule: start at a0 and multiply by `factor` (at most max_increases times)
/// until |δ(a, sd) − δ(∞, sd)| < tolerance for every sd given, δ(∞, sd) being the step
/// function (1 for sd < 0, 0.5 at 0, 0 for sd > 0). Returns the slope reached.
double chooseSigmoidSlope(std::span<const double> signed_distances_m, double a0 = 1.0,
                          double factor = 3.0, int max_increases = 5, double tolerance = 0.1);

/// Σ_m β^m tr(Σ^m), the uncertainty part of paper Eq. 1; `weights` must have one β per region.
double weightedTrace(std::span<const GaussianRegion> regions, std::span<const double> weights);

}  // namespace rfgrasp::belief
