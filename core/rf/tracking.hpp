#pragma once
// Tracking tags across read cycles and deciding, from RF alone, whether a tag is held by the
// gripper: a held tag's position follows the end-effector (paper §III, "the tracked RFID
// location changes with the robot's end-effector").

#include <deque>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "core/geometry/pose.hpp"
#include "core/rf/localizer.hpp"

namespace rfgrasp::rf {

/// One cycle's estimate of a tag as the track keeps it.
struct TrackPoint {
  hw::Timestamp stamp_s = 0.0;  ///< the cycle's last read of the tag
  geometry::Vec3 p_W = geometry::Vec3::Zero();
  geometry::Mat3 Sigma_p = geometry::Mat3::Identity();
};

struct TrackerConfig {
  /// Random-walk process noise of a tag at rest, m per sqrt(s) (it may be nudged).
  double process_noise_m_per_sqrt_s = 0.002;
  /// Chi-square gate (3 dof) on the innovation; beyond it the tag is taken to have moved and
  /// the track restarts from the new estimate. 16.27 is the 99.9 % quantile.
  double gate_chi2 = 16.27;
  std::size_t history = 64;  ///< per-cycle estimates kept
};

/// A tag's filtered position plus the raw per-cycle estimates that made it.
class TagTrack {
 public:
  explicit TagTrack(const TagEstimate& first);
  /// Fuses a new cycle's estimate (Kalman update with a random-walk model), or restarts the
  /// filter when the estimate is outside the gate (the tag moved).
  void update(const TagEstimate& estimate, const TrackerConfig& config);

  [[nodiscard]] const hw::Epc& epc() const { return epc_; }
  [[nodiscard]] const geometry::Vec3& p_W() const { return p_W_; }
  [[nodiscard]] const geometry::Mat3& Sigma_p() const { return Sigma_p_; }
  [[nodiscard]] hw::Timestamp lastSeen_s() const { return last_seen_s_; }
  [[nodiscard]] int moves() const { return moves_; }  ///< times the gate restarted the filter
  [[nodiscard]] const std::deque<TrackPoint>& history() const { return history_; }

 private:
  hw::Epc epc_{};
  geometry::Vec3 p_W_;
  geometry::Mat3 Sigma_p_;
  hw::Timestamp last_seen_s_ = 0.0;
  int moves_ = 0;
  std::deque<TrackPoint> history_;
};

/// Tracks every tag seen; one update per read cycle.
class Tracker {
 public:
  explicit Tracker(TrackerConfig config = {}) : config_(config) {}
  void update(std::span<const TagEstimate> cycle_estimates);
  /// The track of `epc`, or nullptr when it was never seen.
  [[nodiscard]] const TagTrack* find(const hw::Epc& epc) const;
  [[nodiscard]] const std::map<hw::Epc, TagTrack>& tracks() const { return tracks_; }

 private:
  TrackerConfig config_;
  std::map<hw::Epc, TagTrack> tracks_;
};

struct InHandConfig {
  /// Spread of where the tag can sit on a held item relative to the tool centre point, per axis.
  double hold_sigma_m = 0.02;
  /// Allowed change of the tag's position in the gripper frame between cycles (slip, sway).
  double slip_sigma_m = 0.004;
  /// Chi-square gate (3 dof) per cycle for both tests; 11.34 is the 99 % quantile.
  double gate_chi2 = 11.34;
  int min_cycles = 2;              ///< informative cycles needed to decide at all
  double min_pass_fraction = 0.6;  ///< informative cycles that must pass both tests
  /// A cycle whose estimate is less certain than this (largest standard deviation) carries no
  /// evidence either way: with a wide covariance every test would pass.
  double max_sigma_m = 0.03;
  /// Decide "in hand" only when the end-effector moved enough between cycles to tell a held
  /// tag from one left lying next to the fingers.
  bool require_motion = true;
  /// End-effector travel, in units of the localization standard deviation, above which the
  /// consistency test can tell a held tag from one left behind.
  double informative_motion_sigmas = 4.0;
};

struct InHandResult {
  bool in_hand = false;
  int cycles = 0;         ///< informative cycles compared
  int uninformative = 0;  ///< cycles left out because their estimate was too uncertain
  int passed = 0;         ///< cycles that passed both tests
  double max_proximity_chi2 = 0.0;
  double max_consistency_chi2 = 0.0;
  /// Whether the end-effector moved enough for the decision to rest on following, not only on
  /// proximity. A decision without motion cannot tell a held tag from one lying beside the
  /// fingers.
  bool motion_informative = false;
  std::string reason;
};

/// Decides whether the tag follows the end-effector. `observations[i]` is the tag's estimate of
/// cycle i and `T_W_E[i]` the tool centre point's pose during that cycle (same length). Two
/// tests per cycle: the tag is near the tcp (within hold_sigma_m and its own uncertainty), and
/// its position in the tcp frame agrees with the other cycles' (within slip_sigma_m). The answer
/// is false (with the reason) when the evidence is insufficient.
InHandResult inHand(std::span<const TrackPoint> observations, std::span<const geometry::Pose> T_W_E,
                    const InHandConfig& config = {});

}  // namespace rfgrasp::rf
