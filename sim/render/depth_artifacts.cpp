#include "sim/render/depth_artifacts.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "sim/render/pixel_random.hpp"

namespace rfgrasp::sim {

namespace {

// Salts that keep the noise and hole fields of one frame independent of each other and of
// the renderer's own per-pixel draws.
constexpr std::uint64_t kNoiseSalt = 0x6A09E667F3BCC908ull;
constexpr std::uint64_t kHoleSalt = 0xBB67AE8584CAA73Bull;

double ramp(double x, double at_one, double at_zero) {
  if (at_zero <= at_one) return x <= at_one ? 1.0 : 0.0;
  return std::clamp((at_zero - x) / (at_zero - at_one), 0.0, 1.0);
}

}  // namespace

double stereoDepthSigma_m(double z_m, double focal_px, double baseline_m, double subpixel_px) {
  return z_m * z_m * subpixel_px / (focal_px * baseline_m);
}

double holeProbability(const SurfaceSample& surface, const DepthHoleOptions& o) {
  const double cos_in = std::clamp(static_cast<double>(surface.cos_incidence), 0.0, 1.0);
  const double ir_return = std::clamp(static_cast<double>(surface.albedo), 0.0, 1.0) * cos_in;
  const double p_dark =
      o.dark_hole_probability * ramp(ir_return, o.dark_return_full, o.dark_return_none);
  double p_specular = 0.0;
  if (surface.specular) {
    const double incidence_deg = geometry::radToDeg(std::acos(cos_in));
    if (incidence_deg <= o.mirror_cone_deg) {
      p_specular = o.mirror_hole_probability;
    } else if (incidence_deg >= o.grazing_incidence_deg) {
      p_specular = o.grazing_hole_probability;
    } else {
      p_specular = o.specular_hole_probability;
    }
  }
  return 1.0 - (1.0 - p_dark) * (1.0 - p_specular);
}

CorrelatedNormalField::CorrelatedNormalField(std::uint64_t seed, int width_px, int height_px,
                                             int cell_px, double correlated_fraction)
    : white_seed_(detail::splitmix64(seed ^ 0xA54FF53A5F1D36F1ull)),
      width_px_(width_px),
      cell_px_(cell_px),
      nodes_x_(0),
      correlated_gain_(static_cast<float>(std::sqrt(correlated_fraction))),
      white_gain_(static_cast<float>(std::sqrt(1.0 - correlated_fraction))) {
  RFGRASP_CHECK(width_px > 0 && height_px > 0, "noise field needs a positive size");
  RFGRASP_CHECK(cell_px >= 1, "noise field lattice spacing must be at least 1 px");
  RFGRASP_CHECK(correlated_fraction >= 0.0 && correlated_fraction <= 1.0,
                "correlated fraction must lie in [0, 1]");
  nodes_x_ = (width_px - 1) / cell_px + 2;
  const int nodes_y = (height_px - 1) / cell_px + 2;
  const detail::NormalTable& normal = detail::normalTable();
  nodes_.resize(static_cast<std::size_t>(nodes_x_) * static_cast<std::size_t>(nodes_y));
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    nodes_[i] = normal.sample(detail::splitmix64(seed + 0x9E3779B97F4A7C15ull * (i + 1)));
  }
  w1_.resize(static_cast<std::size_t>(cell_px));
  inv_norm_.resize(static_cast<std::size_t>(cell_px));
  for (int k = 0; k < cell_px; ++k) {
    const double w1 = static_cast<double>(k) / cell_px;
    w1_[static_cast<std::size_t>(k)] = static_cast<float>(w1);
    inv_norm_[static_cast<std::size_t>(k)] =
        static_cast<float>(1.0 / std::sqrt((1.0 - w1) * (1.0 - w1) + w1 * w1));
  }
}

float CorrelatedNormalField::at(int u, int v) const {
  const int i = u / cell_px_, j = v / cell_px_;
  const auto ku = static_cast<std::size_t>(u - i * cell_px_);
  const auto kv = static_cast<std::size_t>(v - j * cell_px_);
  const float tx = w1_[ku], ty = w1_[kv];
  const std::size_t n00 = static_cast<std::size_t>(j) * static_cast<std::size_t>(nodes_x_) +
                          static_cast<std::size_t>(i);
  const std::size_t n10 = n00 + static_cast<std::size_t>(nodes_x_);
  const float top = (1.0f - tx) * nodes_[n00] + tx * nodes_[n00 + 1];
  const float bottom = (1.0f - tx) * nodes_[n10] + tx * nodes_[n10 + 1];
  // Sum of w_i w_j n_ij over the four nodes has variance (sum w_i^2)(sum w_j^2).
  const float lattice = ((1.0f - ty) * top + ty * bottom) * inv_norm_[ku] * inv_norm_[kv];
  if (white_gain_ == 0.0f) return correlated_gain_ * lattice;
  const std::size_t px = static_cast<std::size_t>(v) * static_cast<std::size_t>(width_px_) +
                         static_cast<std::size_t>(u);
  const float white =
      detail::normalTable().sample(detail::splitmix64(white_seed_ ^ (px * 0xD1B54A32D192ED03ull)));
  return correlated_gain_ * lattice + white_gain_ * white;
}

DepthArtifacts::DepthArtifacts(const StereoNoiseOptions& noise, const DepthHoleOptions& holes,
                               const hw::CameraIntrinsics& K, std::uint64_t frame_seed)
    : hole_options_(holes) {
  if (noise.enabled) {
    const double f = noise.focal_px > 0.0 ? noise.focal_px : K.fx_px;
    RFGRASP_CHECK(f > 0.0 && noise.baseline_m > 0.0 && noise.subpixel_px >= 0.0,
                  "stereo noise needs a positive focal length and baseline");
    sigma_per_z2_ =
        static_cast<float>(stereoDepthSigma_m(1.0, f, noise.baseline_m, noise.subpixel_px));
    noise_.emplace(detail::splitmix64(frame_seed ^ kNoiseSalt), K.width_px, K.height_px,
                   noise.correlation_px, noise.correlated_fraction);
  }
  if (holes.enabled) {
    holes_field_.emplace(detail::splitmix64(frame_seed ^ kHoleSalt), K.width_px, K.height_px,
                         holes.blob_px, holes.blob_correlated_fraction);
  }
}

bool DepthArtifacts::hole(int u, int v, const SurfaceSample& surface) const {
  if (!holes_field_) return false;
  const double p = holeProbability(surface, hole_options_);
  if (p <= 0.0) return false;
  if (p >= 1.0) return true;
  // P(Phi(g) < p) = p for a standard normal g.
  const double g = holes_field_->at(u, v);
  return 0.5 * std::erfc(-g / std::sqrt(2.0)) < p;
}

float DepthArtifacts::noisy(int u, int v, float z) const {
  if (!noise_) return z;
  return z + sigma_per_z2_ * z * z * noise_->at(u, v);
}

}  // namespace rfgrasp::sim
