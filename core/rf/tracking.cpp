#include "core/rf/tracking.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace rfgrasp::rf {

using geometry::Mat3;
using geometry::Vec3;

namespace {
TrackPoint toPoint(const TagEstimate& e) { return {e.last_seen_s, e.p_W, e.Sigma_p}; }

double chi2(const Vec3& r, const Mat3& S) { return r.dot(S.ldlt().solve(r)); }
}  // namespace

TagTrack::TagTrack(const TagEstimate& first)
    : epc_(first.epc), p_W_(first.p_W), Sigma_p_(first.Sigma_p), last_seen_s_(first.last_seen_s) {
  history_.push_back(toPoint(first));
}

void TagTrack::update(const TagEstimate& e, const TrackerConfig& config) {
  const double dt = std::max(0.0, e.last_seen_s - last_seen_s_);
  const double q = config.process_noise_m_per_sqrt_s;
  const Mat3 P = Sigma_p_ + Mat3::Identity() * q * q * dt;
  const Vec3 nu = e.p_W - p_W_;
  const Mat3 S = P + e.Sigma_p;
  if (chi2(nu, S) > config.gate_chi2) {
    p_W_ = e.p_W;
    Sigma_p_ = e.Sigma_p;
    ++moves_;
  } else {
    const Mat3 K = P * S.inverse();
    p_W_ += K * nu;
    Sigma_p_ = (Mat3::Identity() - K) * P;
    Sigma_p_ = 0.5 * (Sigma_p_ + Sigma_p_.transpose()).eval();
  }
  last_seen_s_ = std::max(last_seen_s_, e.last_seen_s);
  history_.push_back(toPoint(e));
  while (history_.size() > config.history) history_.pop_front();
}

void Tracker::update(std::span<const TagEstimate> cycle_estimates) {
  for (const auto& e : cycle_estimates) {
    auto it = tracks_.find(e.epc);
    if (it == tracks_.end()) {
      tracks_.emplace(e.epc, TagTrack(e));
    } else {
      it->second.update(e, config_);
    }
  }
}

const TagTrack* Tracker::find(const hw::Epc& epc) const {
  const auto it = tracks_.find(epc);
  return it == tracks_.end() ? nullptr : &it->second;
}

InHandResult inHand(std::span<const TrackPoint> all_obs, std::span<const geometry::Pose> all_T_W_E,
                    const InHandConfig& config) {
  InHandResult res;
  if (all_obs.size() != all_T_W_E.size()) {
    res.reason =
        fmt::format("{} observations but {} end-effector poses", all_obs.size(), all_T_W_E.size());
    return res;
  }
  std::vector<TrackPoint> obs;
  std::vector<geometry::Pose> T_W_E;
  for (std::size_t i = 0; i < all_obs.size(); ++i) {
    const double sigma =
        std::sqrt(std::max(0.0, all_obs[i].Sigma_p.eigenvalues().real().maxCoeff()));
    if (!(sigma <= config.max_sigma_m)) {
      ++res.uninformative;
      continue;
    }
    obs.push_back(all_obs[i]);
    T_W_E.push_back(all_T_W_E[i]);
  }
  res.cycles = static_cast<int>(obs.size());
  if (res.cycles < config.min_cycles) {
    res.reason = fmt::format("inconclusive: {} cycles with a certain enough estimate; need {}",
                             res.cycles, config.min_cycles);
    return res;
  }
  // The tag in the tcp frame per cycle, and its precision-weighted mean.
  const double hold2 = config.hold_sigma_m * config.hold_sigma_m;
  const double slip2 = config.slip_sigma_m * config.slip_sigma_m;
  std::vector<Vec3> rho(obs.size());
  std::vector<Mat3> S(obs.size());
  Mat3 info_sum = Mat3::Zero();
  Vec3 weighted = Vec3::Zero();
  double max_sigma = 0.0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Mat3 R = T_W_E[i].linear();
    rho[i] = R.transpose() * (obs[i].p_W - T_W_E[i].translation());
    S[i] = R.transpose() * obs[i].Sigma_p * R;
    const Mat3 Si = (S[i] + Mat3::Identity() * slip2).inverse();
    info_sum += Si;
    weighted += Si * rho[i];
    max_sigma = std::max(max_sigma, std::sqrt(obs[i].Sigma_p.eigenvalues().real().maxCoeff()));
  }
  const Vec3 rho_mean = info_sum.ldlt().solve(weighted);
  double max_travel = 0.0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    for (std::size_t j = i + 1; j < obs.size(); ++j) {
      max_travel = std::max(max_travel, (T_W_E[i].translation() - T_W_E[j].translation()).norm());
    }
  }
  res.motion_informative =
      max_travel > config.informative_motion_sigmas * std::max(max_sigma, config.slip_sigma_m);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const double prox = chi2(rho[i], S[i] + Mat3::Identity() * hold2);
    const double cons = chi2(rho[i] - rho_mean, S[i] + Mat3::Identity() * slip2);
    res.max_proximity_chi2 = std::max(res.max_proximity_chi2, prox);
    res.max_consistency_chi2 = std::max(res.max_consistency_chi2, cons);
    if (prox <= config.gate_chi2 && cons <= config.gate_chi2) ++res.passed;
  }
  const bool follows = res.passed >= config.min_pass_fraction * res.cycles;
  if (follows && config.require_motion && !res.motion_informative) {
    res.reason = fmt::format(
        "inconclusive: the end-effector moved {:.3f} m, too little to tell "
        "a held tag from one beside the fingers",
        max_travel);
    return res;
  }
  res.in_hand = follows;
  res.reason =
      res.in_hand
          ? fmt::format("tag followed the end-effector in {}/{} cycles", res.passed, res.cycles)
          : fmt::format(
                "tag did not follow the end-effector ({}/{} cycles passed; max "
                "proximity chi2 {:.1f}, max consistency chi2 {:.1f})",
                res.passed, res.cycles, res.max_proximity_chi2, res.max_consistency_chi2);
  return res;
}

}  // namespace rfgrasp::rf
