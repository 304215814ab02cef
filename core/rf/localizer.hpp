#pragma once
// Phase-based 3-D localization of UHF RFID tags from the reads of fixed antennas over hopped
// channels. Model of one read of a tag at p_W by antenna a on a channel of frequency f:
//
//   phase = 4*pi*f*d_a(p)/c + theta_tag + psi_a + noise   (mod 2*pi),  d_a(p) = |p - A_a|
//
// theta_tag is the tag's unknown backscatter phase (the same for every antenna) and psi_a the
// antenna's cable/port phase, known after calibration with a reference tag at a known pose.
// Within one antenna the slope of the phase across frequency gives the range (coarse: the
// 25 MHz band resolves a few cm); across antennas the carrier phase differences give range
// differences at sub-millimetre precision but modulo half a wavelength. The localizer
// combines both: a hologram (the likelihood with theta marginalised by its maximum) on a grid
// over the search volume, then Levenberg-Marquardt on wrapped phase residuals from the best
// local maxima, and a covariance from the inverse Gauss-Newton Hessian scaled by the residual
// variance, widened by competing maxima (wavelength ambiguity) and bounded by the search volume.
//
// Nothing here knows where a tag really is; it sees reads, antenna poses and a calibration.

#include <map>
#include <span>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::rf {

inline constexpr double kSpeedOfLight_m_s = 299792458.0;

/// How the unknown constant phase offsets of the reads are modelled.
enum class OffsetModel {
  /// psi_a known from calibration; one unknown offset per tag shared by all antennas. Uses the
  /// carrier phase across antennas: millimetre-level precision.
  kCalibratedAntennas,
  /// One unknown offset per (tag, antenna); only the phase slope across channels is used, so
  /// each antenna measures a coarse range. Needs no calibration; centimetre-level precision.
  kPerTagAntenna,
};

struct LocalizerConfig {
  /// Where tags can be (the table and the space above it, up to what the gripper can lift).
  /// Estimates are restricted to it; it also excludes the mirror images below the table.
  geometry::Aabb search_volume_W{{0.20, -0.65, -0.02}, {1.10, 0.65, 0.60}};
  double grid_step_m = 0.02;           ///< hologram grid spacing (main lobes are ~3-5 cm wide)
  int candidates = 8;                  ///< grid local maxima refined by Levenberg-Marquardt
  int max_iterations = 20;             ///< per candidate
  double huber_rad = 0.35;             ///< robust loss threshold on a channel's mean residual
  double covariance_floor_m = 0.003;   ///< added in quadrature to each axis (model error)
  double merge_distance_m = 0.005;     ///< refined candidates closer than this are one
  OffsetModel offset_model = OffsetModel::kCalibratedAntennas;
};

/// Per-antenna phase offsets psi_a (rad) by antenna port; a common constant may remain in all
/// of them (it is absorbed by each tag's own offset).
struct AntennaCalibration {
  std::map<int, double> phase_offset_rad;
};

/// A tag's located position and its uncertainty.
struct TagEstimate {
  hw::Epc epc{};
  geometry::Vec3 p_W = geometry::Vec3::Zero();
  geometry::Mat3 Sigma_p = geometry::Mat3::Identity();  ///< covariance of p_W, m^2
  int read_count = 0;
  int antenna_count = 0;  ///< antennas that contributed reads
  int channel_count = 0;  ///< distinct channel frequencies among the reads
  hw::Timestamp first_seen_s = 0.0;
  hw::Timestamp last_seen_s = 0.0;
  double phase_rms_rad = 0.0;  ///< per-read residual at the estimate (noise plus model error)
  double ambiguity = 0.0;      ///< probability that another local maximum is the true one
};

/// Estimates per-antenna offsets from reads of a reference tag at a known position p_W_ref.
/// Fails (kFailedPrecondition) when an antenna has fewer than `min_reads_per_antenna` reads,
/// naming the antenna.
Expected<AntennaCalibration> calibrateAntennas(std::span<const hw::TagRead> reads,
                                               const hw::Epc& reference_epc,
                                               const geometry::Vec3& p_W_ref,
                                               std::span<const hw::AntennaInfo> antennas,
                                               int min_reads_per_antenna = 10);

class Localizer {
 public:
  /// Fails when the antenna list is empty, has duplicate ports, or the config is invalid.
  static Expected<Localizer> create(std::vector<hw::AntennaInfo> antennas,
                                    LocalizerConfig config = {});

  /// Required before localizing with OffsetModel::kCalibratedAntennas; must name every port.
  Expected<void> setCalibration(AntennaCalibration calibration);
  [[nodiscard]] bool calibrated() const { return calibrated_; }

  /// Locates the tag whose reads are given (all with the same EPC). Returns kNotFound when
  /// there are no reads ("not seen"), kInvalidArgument for mixed EPCs, unknown antenna ports or
  /// non-finite values, kFailedPrecondition when calibration is required but missing.
  [[nodiscard]] Expected<TagEstimate> localize(std::span<const hw::TagRead> reads) const;

  /// Groups reads by EPC and locates each tag; tags that fail are left out.
  [[nodiscard]] std::vector<TagEstimate> localizeAll(std::span<const hw::TagRead> reads) const;

  [[nodiscard]] const LocalizerConfig& config() const { return config_; }
  [[nodiscard]] const std::vector<hw::AntennaInfo>& antennas() const { return antennas_; }

 private:
  Localizer(std::vector<hw::AntennaInfo> antennas, LocalizerConfig config);

  std::vector<hw::AntennaInfo> antennas_;
  LocalizerConfig config_;
  std::vector<double> offsets_rad_;  // per antenna index, from the calibration
  bool calibrated_ = false;
};

}  // namespace rfgrasp::rf
