#include "core/belief/observation_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rfgrasp::belief {

Expected<Frustum> Frustum::fromIntrinsics(const hw::CameraIntrinsics& in, double far_cap_m) {
  if (in.width_px <= 0 || in.height_px <= 0 || !(in.fx_px > 0.0) || !(in.fy_px > 0.0))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("camera intrinsics need a positive size and focal lengths (got "
                            "{}x{} px, fx {} fy {})",
                            in.width_px, in.height_px, in.fx_px, in.fy_px));
  if (!(in.depth_min_m >= 0.0) || !(in.depth_max_m > in.depth_min_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("camera depth range must satisfy 0 <= min < max (got {} .. {} m)",
                            in.depth_min_m, in.depth_max_m));
  if (!(far_cap_m > in.depth_min_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("far cap {} m must exceed the camera's minimum depth {} m", far_cap_m,
                            in.depth_min_m));
  Frustum f;
  f.tan_left = (in.cx_px + 0.5) / in.fx_px;
  f.tan_right = (in.width_px - 0.5 - in.cx_px) / in.fx_px;
  f.tan_top = (in.cy_px + 0.5) / in.fy_px;
  f.tan_bottom = (in.height_px - 0.5 - in.cy_px) / in.fy_px;
  if (f.tan_left <= -f.tan_right || f.tan_top <= -f.tan_bottom)
    return fail(ErrorCode::kInvalidArgument,
                "camera principal point leaves an empty field of view");
  f.near_m = in.depth_min_m;
  f.far_m = std::min(in.depth_max_m, far_cap_m);
  return f;
}

Expected<void> ObservationModel::validate() const {
  if (!(sigma_obs_m > 0.0) || !std::isfinite(sigma_obs_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("observation model: sigma_obs_m must be > 0 (got {})", sigma_obs_m));
  if (!(sigmoid_slope_per_m > 0.0) || !std::isfinite(sigmoid_slope_per_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("observation model: sigmoid_slope_per_m must be > 0 (got {})",
                            sigmoid_slope_per_m));
  if (!(process_noise_m2 >= 0.0) || !std::isfinite(process_noise_m2))
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("observation model: process_noise_m2 must be >= 0 (got {})", process_noise_m2));
  return {};
}

namespace {

/// Range of the first occupied voxel between eye and p (kNoHit when p is in plain view).
double blockedAt(const geometry::Vec3& eye, const geometry::Vec3& p, const OcclusionQuery& q) {
  const geometry::Vec3 d = p - eye;
  const double r = d.norm();
  if (r < 1e-9) return OcclusionQuery::kNoHit;
  return q.firstOccupiedRange(eye, d / r, r);
}

}  // namespace

double shadowSignedDistance(const geometry::Vec3& eye, const geometry::Vec3& x,
                            const OcclusionQuery* occlusion, const ShadowSearch& search) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (occlusion == nullptr) return kNone;
  const geometry::Vec3 ray = x - eye;
  const double range = ray.norm();
  if (range < 1e-9) return kNone;
  const double r_hit = blockedAt(eye, x, *occlusion);
  const bool shadowed = std::isfinite(r_hit);
  if (!search.enabled) return shadowed ? range - r_hit : kNone;
  // Offsets across the ray, on a doubling ladder up to the cap, then bisection.
  const double cap = shadowed ? std::min(range - r_hit, search.max_offset_m) : search.max_offset_m;
  const geometry::Vec3 n = ray / range;
  const geometry::Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  double best = cap;
  for (int k = 0; k < search.directions; ++k) {
    const double phi = 2.0 * geometry::kPi * k / search.directions;
    const geometry::Vec3 e = std::cos(phi) * e1 + std::sin(phi) * e2;
    double lo = 0.0;
    for (double s = std::min(0.005, best); s <= best + 1e-12; s = std::min(2.0 * s, best)) {
      const bool changes = std::isfinite(blockedAt(eye, x + s * e, *occlusion)) != shadowed;
      if (changes) {
        double hi = s;
        for (int b = 0; b < search.bisections; ++b) {
          const double mid = 0.5 * (lo + hi);
          if (std::isfinite(blockedAt(eye, x + mid * e, *occlusion)) != shadowed)
            hi = mid;
          else
            lo = mid;
        }
        best = std::min(best, hi);
        break;
      }
      lo = s;
      if (s >= best) break;
    }
  }
  return shadowed ? best : -best;
}

double visibilitySignedDistance(const Frustum& frustum, const geometry::Pose& T_W_C,
                                const geometry::Vec3& x_W, const OcclusionQuery* occlusion,
                                const ShadowSearch& search) {
  const geometry::Vec3 x_C = toCamera(T_W_C, x_W);
  const double sd_f = frustumSignedDistance<double>(frustum, x_C);
  // Outside the frustum by more than the search reaches, occluders cannot change the answer.
  if (occlusion == nullptr || (search.enabled && sd_f > search.max_offset_m)) return sd_f;
  return std::max(sd_f, shadowSignedDistance(T_W_C.translation(), x_W, occlusion, search));
}

RegionObservation observeRegion(const GaussianRegion& region, const geometry::Pose& T_W_C,
                                const Frustum& frustum, const ObservationModel& model,
                                const OcclusionQuery* occlusion) {
  RegionObservation out;
  out.signed_distance_m =
      visibilitySignedDistance(frustum, T_W_C, region.mean_W, occlusion, model.shadow);
  out.delta = visibilityGate(out.signed_distance_m, model.sigmoid_slope_per_m);
  out.Sigma = ekfCovarianceUpdate<double>(region.Sigma, out.delta, model);
  return out;
}

std::vector<GaussianRegion> observeRegions(std::span<const GaussianRegion> regions,
                                           const geometry::Pose& T_W_C, const Frustum& frustum,
                                           const ObservationModel& model,
                                           const OcclusionQuery* occlusion) {
  std::vector<GaussianRegion> out(regions.begin(), regions.end());
  for (auto& r : out) r.Sigma = observeRegion(r, T_W_C, frustum, model, occlusion).Sigma;
  return out;
}

double chooseSigmoidSlope(std::span<const double> signed_distances_m, double a0, double factor,
                          int max_increases, double tolerance) {
  RFGRASP_CHECK(a0 > 0.0 && factor > 1.0 && max_increases >= 0, "bad slope schedule");
  double a = a0;
  for (int step = 0;; ++step) {
    double worst = 0.0;
    for (double sd : signed_distances_m) {
      const double limit = sd < 0.0 ? 1.0 : (sd > 0.0 ? 0.0 : 0.5);
      worst = std::max(worst, std::abs(visibilityGate(sd, a) - limit));
    }
    if (worst < tolerance || step == max_increases) return a;
    a *= factor;
  }
}

double weightedTrace(std::span<const GaussianRegion> regions, std::span<const double> weights) {
  RFGRASP_CHECK(regions.size() == weights.size(), "one weight per region");
  double sum = 0.0;
  for (std::size_t i = 0; i < regions.size(); ++i) sum += weights[i] * regions[i].Sigma.trace();
  return sum;
}

}  // namespace rfgrasp::belief
