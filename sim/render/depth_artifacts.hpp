#pragma once
// Depth errors of an active-stereo camera (Intel RealSense D415) beyond the renderer's ideal
// model, for the independent world (sim.sensors: independent): noise whose RMS grows with z^2
// and that is correlated between neighbouring pixels, and holes (depth 0) on dark surfaces and
// on specular (metal) ones seen at mirror or grazing angles. Both are off by default; the
// renderer applies them when RenderOptions::stereo_noise / depth_holes are enabled.
//
// Figures from Intel's documentation (D400-series datasheet; the white paper "Tuning depth
// cameras for best performance"):
//  - the D415's two depth imagers are 55 mm apart (stereo baseline); depth field of view about
//    65 x 40 deg;
//  - depth RMS error = z^2 * subpixel / (focal_px * baseline), focal_px = 0.5 * x_res /
//    tan(HFOV / 2) at the depth stream's resolution, and a subpixel RMS of about 0.08 px on a
//    well-textured surface (it grows on poor texture);
//  - depth is computed by matching blocks of pixels between the two imagers, so neighbouring
//    pixels share most of their window and their errors;
//  - low-reflectivity (dark) surfaces return too little of the projected IR pattern and of
//    passive texture, and shiny surfaces mirror it away or saturate; both leave holes.
//
// The rest are modelling choices, documented at each option: the correlation length and
// share, the hole probabilities and thresholds. The albedo used for the IR return is the mean
// of the surface's linear RGB albedo (the projector works at 850 nm; dark dyes are usually
// dark there too).
//
// Randomness: everything is a pure function of a frame seed and the pixel, so a frame does not
// depend on the thread count.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/hw/types.hpp"

namespace rfgrasp::sim {

/// Stereo depth noise: sigma_z = z^2 * subpixel_px / (focal_px * baseline_m) (Intel's formula
/// above), as a unit-variance Gaussian field scaled per pixel. The field is the sum of a
/// correlated part (independent normals on a lattice `correlation_px` apart, interpolated
/// bilinearly and renormalised to unit variance) and a white part, with `correlated_fraction`
/// of the variance in the first: pixels next to each other have error correlation of about
/// 0.9 * correlated_fraction, pixels two lattice steps or more apart none.
struct StereoNoiseOptions {
  bool enabled = false;
  double baseline_m = 0.055;  ///< D415 datasheet
  double subpixel_px = 0.08;  ///< Intel's typical subpixel RMS on a textured surface
  /// Focal length in pixels of the disparity; 0 = the frame's fx (depth is registered to it).
  double focal_px = 0.0;
  int correlation_px = 4;            ///< lattice spacing of the correlated part (block size)
  double correlated_fraction = 0.8;  ///< share of the variance that is correlated, [0, 1]
};

/// Holes: a pixel has no depth with a probability from what it sees (holeProbability). The
/// draws are blobs, as failed block matches are: a pixel is a hole where a correlated
/// unit-normal field (as StereoNoiseOptions', on its own seed) lies below the probability's
/// normal quantile, so each pixel is a hole with exactly that probability while holes clump.
struct DepthHoleOptions {
  bool enabled = false;
  /// Dark surfaces. The IR return of a matte surface relative to white at normal incidence is
  /// r = albedo * cos(incidence). At r <= dark_return_full the hole probability is
  /// dark_hole_probability, at r >= dark_return_none it is 0, linear in between. (A white
  /// table at normal incidence has r ~ 0.8; a black plastic one ~ 0.03.)
  double dark_return_full = 0.04;
  double dark_return_none = 0.12;
  double dark_hole_probability = 0.9;
  /// Specular (metal) surfaces: within `mirror_cone_deg` of normal incidence the projector's
  /// pattern comes straight back (the projector sits between the imagers) and saturates; past
  /// `grazing_incidence_deg` it glances off and almost nothing returns; in between a metal
  /// surface still shows some holes.
  double mirror_cone_deg = 10.0;
  double mirror_hole_probability = 0.85;
  double grazing_incidence_deg = 65.0;
  double grazing_hole_probability = 0.6;
  double specular_hole_probability = 0.03;
  int blob_px = 4;                         ///< lattice spacing of the hole field
  double blob_correlated_fraction = 0.75;  ///< share of the hole field's variance that clumps
};

/// What a pixel sees, for the hole model.
struct SurfaceSample {
  float albedo = 0.5f;         ///< mean linear albedo, [0, 1]
  float cos_incidence = 1.0f;  ///< cosine between the surface normal and the ray back to the camera
  bool specular = false;       ///< metal
};

/// sigma_z of a stereo camera at depth z (Intel's formula above).
double stereoDepthSigma_m(double z_m, double focal_px, double baseline_m, double subpixel_px);

/// The probability that a pixel showing `surface` has no depth (DepthHoleOptions' model; the
/// dark and specular causes combine as independent ones).
double holeProbability(const SurfaceSample& surface, const DepthHoleOptions& options);

/// A unit-variance Gaussian field over a width x height image: sqrt(f) times a lattice field
/// (normals `cell_px` apart, bilinear, renormalised) plus sqrt(1 - f) times white noise.
class CorrelatedNormalField {
 public:
  CorrelatedNormalField(std::uint64_t seed, int width_px, int height_px, int cell_px,
                        double correlated_fraction);
  [[nodiscard]] float at(int u, int v) const;

 private:
  std::uint64_t white_seed_;
  int width_px_, cell_px_, nodes_x_;
  float correlated_gain_, white_gain_;
  std::vector<float> nodes_;
  std::vector<float> w1_;        // bilinear weight of the next node, by offset in the cell
  std::vector<float> inv_norm_;  // 1 / sqrt(w0^2 + w1^2), by offset
};

/// The artefacts of one frame, built from its seed; pixels are then queried from any thread.
class DepthArtifacts {
 public:
  DepthArtifacts(const StereoNoiseOptions& noise, const DepthHoleOptions& holes,
                 const hw::CameraIntrinsics& K, std::uint64_t frame_seed);
  [[nodiscard]] bool noiseOn() const { return noise_.has_value(); }
  [[nodiscard]] bool holesOn() const { return holes_field_.has_value(); }
  /// Whether pixel (u, v) showing `surface` is a hole (false when holes are off).
  [[nodiscard]] bool hole(int u, int v, const SurfaceSample& surface) const;
  /// The measured depth at (u, v) for a true depth z (z itself when the noise is off).
  [[nodiscard]] float noisy(int u, int v, float z) const;

 private:
  DepthHoleOptions hole_options_;
  float sigma_per_z2_ = 0.0f;  // sigma_z / z^2, 1/m
  std::optional<CorrelatedNormalField> noise_;
  std::optional<CorrelatedNormalField> holes_field_;
};

}  // namespace rfgrasp::sim
