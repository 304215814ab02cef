#include "tools/rfgrasp-bench/rf_bench.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "core/rf/epc.hpp"
#include "core/rf/localizer.hpp"
#include "core/rf/locate.hpp"
#include "core/rf/tracking.hpp"
#include "sim/rf/independent_channel.hpp"
#include "sim/rf/rf_channel.hpp"

namespace rfgrasp::bench {
namespace {

using geometry::Mat3;
using geometry::Pose;
using geometry::Vec3;
using sim::Material;
using sim::RfOccluder;
using sim::SimTag;

constexpr double kPi = std::numbers::pi;

enum class Scene { kOpen, kCover, kBox, kPile };
constexpr std::array<const char*, 4> kSceneNames{"open", "cloth_cover", "cardboard_box", "pile"};

// Items are tagged with SGTIN-96 EPCs of a few classes; the serial makes each tag unique.
constexpr std::array<const char*, 3> kGtins{"00614141123452", "10614141000019", "80614141123458"};

hw::Epc makeEpc(std::size_t klass, std::uint64_t serial) {
  auto s = rf::sgtinFromGtin(kGtins[klass % kGtins.size()], 7, serial);
  RFGRASP_CHECK(s.has_value(), "the bench's GTINs are valid");
  auto epc = rf::encodeSgtin96(*s);
  RFGRASP_CHECK(epc.has_value(), "the bench's SGTINs encode");
  return *epc;
}

Pose poseAt(const Vec3& p, const Mat3& R = Mat3::Identity()) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A tag on an item: random yaw, sometimes tilted (items lie in any orientation in a pile).
Mat3 randomTagRotation(std::mt19937_64& rng) {
  const double yaw = uniform(rng, -kPi, kPi);
  const double pitch = uniform(rng, 0.0, 1.0) < 0.3 ? uniform(rng, -kPi / 2, kPi / 2) : 0.0;
  const double roll = uniform(rng, -kPi, kPi);
  return geometry::rotationFromRpy({roll, pitch, yaw});
}

struct Trial {
  Scene scene = Scene::kOpen;
  SimTag target;
  std::vector<SimTag> others;
  std::vector<RfOccluder> occluders;
};

Trial makeTrial(std::mt19937_64& rng, int index) {
  Trial t;
  t.scene = static_cast<Scene>(index % 4);
  const Vec3 p(uniform(rng, 0.30, 1.00), uniform(rng, -0.55, 0.55), uniform(rng, 0.0, 0.08));
  t.target = {makeEpc(static_cast<std::size_t>(index), 1000 + static_cast<std::uint64_t>(index)),
              poseAt(p, randomTagRotation(rng)), std::nullopt};
  // A box shell around a point: the tag is inside, every path crosses one wall.
  auto shellAround = [&](const Vec3& c, double half_xy_lo, double half_xy_hi, double above,
                         Material m) {
    const double top = c.z() + above;
    const Vec3 half(uniform(rng, half_xy_lo, half_xy_hi), uniform(rng, half_xy_lo, half_xy_hi),
                    top / 2.0);
    const Vec3 centre(c.x() + uniform(rng, -0.4, 0.4) * (half.x() - 0.01),
                      c.y() + uniform(rng, -0.4, 0.4) * (half.y() - 0.01), top / 2.0);
    const Mat3 R = Eigen::AngleAxisd(uniform(rng, -kPi, kPi), Vec3::UnitZ()).toRotationMatrix();
    return RfOccluder{poseAt(centre, R), half, m};
  };
  switch (t.scene) {
    case Scene::kOpen:
      break;
    case Scene::kCover:
      t.occluders.push_back(shellAround(p, 0.10, 0.25, uniform(rng, 0.03, 0.12), Material::kCloth));
      break;
    case Scene::kBox:
      t.occluders.push_back(
          shellAround(p, 0.05, 0.14, uniform(rng, 0.02, 0.10), Material::kCardboard));
      break;
    case Scene::kPile: {
      const int n = std::uniform_int_distribution<int>(3, 6)(rng);
      for (int i = 0; i < n; ++i) {
        const Material m = uniform(rng, 0.0, 1.0) < 0.6 ? Material::kCardboard : Material::kCloth;
        const Vec3 half(uniform(rng, 0.03, 0.10), uniform(rng, 0.03, 0.10),
                        uniform(rng, 0.02, 0.06));
        const Vec3 c(p.x() + uniform(rng, -0.12, 0.12), p.y() + uniform(rng, -0.12, 0.12),
                     half.z() + uniform(rng, 0.0, 0.08));
        const Mat3 R = Eigen::AngleAxisd(uniform(rng, -kPi, kPi), Vec3::UnitZ()).toRotationMatrix();
        t.occluders.push_back({poseAt(c, R), half, m});
      }
      if (uniform(rng, 0.0, 1.0) < 0.5) {
        t.occluders.push_back(
            shellAround(p, 0.15, 0.25, uniform(rng, 0.06, 0.15), Material::kCloth));
      }
      const int tags = std::uniform_int_distribution<int>(2, 4)(rng);
      for (int i = 0; i < tags; ++i) {
        const Vec3 q(p.x() + uniform(rng, -0.15, 0.15), p.y() + uniform(rng, -0.15, 0.15),
                     uniform(rng, 0.0, 0.12));
        t.others.push_back({makeEpc(static_cast<std::size_t>(i),
                                    100000 + static_cast<std::uint64_t>(index) * 10 + i),
                            poseAt(q, randomTagRotation(rng)), std::nullopt});
      }
      break;
    }
  }
  return t;
}

std::vector<hw::TagRead> readsOf(const std::vector<hw::TagRead>& reads, const hw::Epc& epc) {
  std::vector<hw::TagRead> out;
  for (const auto& r : reads) {
    if (r.epc == epc) out.push_back(r);
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// CPU time of this thread: what one core spends, whatever else the machine is running.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Timed {
  Expected<rf::TagEstimate> estimate;
  double ms = 0.0;      // wall clock
  double cpu_ms = 0.0;  // thread CPU time
};

Timed timedLocalize(const rf::Localizer& loc, const std::vector<hw::TagRead>& reads) {
  const double c0 = threadCpuMs();
  const auto t0 = std::chrono::steady_clock::now();
  auto e = loc.localize(reads);
  const auto t1 = std::chrono::steady_clock::now();
  const double c1 = threadCpuMs();
  return {std::move(e), std::chrono::duration<double, std::milli>(t1 - t0).count(), c1 - c0};
}

}  // namespace

Expected<std::string> runRfBench(const RfBenchOptions& opt) {
  if (opt.trials < 1) return fail(ErrorCode::kInvalidArgument, "--trials must be >= 1");
  if (!(opt.cycle_s > 0.0) || !(opt.verify_cycle_s > 0.0) || !(opt.max_window_s >= opt.cycle_s)) {
    return fail(ErrorCode::kInvalidArgument,
                "--cycle and --verify-cycle must be > 0 and --max-window >= --cycle");
  }
  sim::RfChannelConfig cfg = sim::RfChannelConfig::defaults();
  if (!opt.channel_file.empty()) {
    auto loaded = sim::loadRfChannelConfig(opt.channel_file);
    if (!loaded) return std::unexpected(loaded.error());
    cfg = *loaded;
  }
  cfg.seed = opt.seed;
  std::unique_ptr<sim::SimRfWorld> channel;
  if (opt.world == "independent" && !opt.channel_file.empty()) {
    return fail(ErrorCode::kInvalidArgument,
                "--channel configures the ideal world's channel; drop it with --world independent");
  }
  if (opt.world == "independent") {
    // Published propagation physics (sim/rf/independent_channel.hpp): the same antenna poses,
    // on cables of 3 to 6 m, with multipath, polarisation, dispersion and Gen2 read sharing.
    sim::IndependentRfConfig ind = sim::IndependentRfConfig::defaults();
    ind.seed = opt.seed;
    if (auto off = sim::switchOff(ind, opt.without); !off) {
      return std::unexpected(off.error().withContext("--without"));
    }
    auto made = sim::IndependentRfChannel::create(ind);
    if (!made) return std::unexpected(made.error());
    channel = std::make_unique<sim::IndependentRfChannel>(std::move(*made));
  } else if (!opt.without.empty()) {
    return fail(ErrorCode::kInvalidArgument,
                "--without switches off effects of --world independent only");
  } else if (opt.world == "ideal") {
    auto made = sim::RfChannel::create(cfg);
    if (!made) return std::unexpected(made.error());
    channel = std::make_unique<sim::RfChannel>(std::move(*made));
  } else {
    return fail(ErrorCode::kInvalidArgument, "--world: expected ideal or independent");
  }
  const auto antennas = channel->antennas();

  // Installation: reference tags at known spots (one on the table, two on posts at different
  // heights) calibrate the antenna phases and the table's reflection coefficient; they are
  // removed afterwards.
  const rf::LocalizerConfig loc_cfg;
  const std::vector<rf::ReferenceTag> refs{{makeEpc(0, 1), {0.30, -0.55, 0.0}},
                                           {makeEpc(0, 2), {0.95, 0.45, 0.12}},
                                           {makeEpc(0, 3), {0.55, 0.15, 0.22}}};
  std::vector<SimTag> ref_tags;
  for (const auto& r : refs) {
    ref_tags.push_back(
        {r.epc, poseAt(r.p_W, geometry::rotationFromRpy({0, 0, kPi / 4})), std::nullopt});
  }
  channel->setTags(ref_tags);
  auto cal_reads = channel->readCycle(6.0);
  if (!cal_reads) return std::unexpected(cal_reads.error());
  auto cal = rf::calibrateAntennas(*cal_reads, refs, antennas, loc_cfg);
  if (!cal) return std::unexpected(cal.error());

  auto localizer = rf::Localizer::create(antennas, loc_cfg);
  if (!localizer) return std::unexpected(localizer.error());
  if (auto ok = localizer->setCalibration(*cal); !ok) return std::unexpected(ok.error());
  rf::LocalizerConfig base_cfg;
  base_cfg.offset_model = rf::OffsetModel::kPerTagAntenna;
  auto baseline = rf::Localizer::create(antennas, base_cfg);
  if (!baseline) return std::unexpected(baseline.error());

  std::mt19937_64 rng(opt.seed * 0x9E3779B97F4A7C15ull + 17);
  std::vector<double> err, err_occluded, times, cpu_times, base_err, base_times, reads_per_tag,
      windows;
  std::vector<double> fix_err, fix_windows;
  std::array<std::vector<double>, 4> err_scene;
  int not_seen = 0, base_not_seen = 0, consistent = 0;
  int hand_total = 0, hand_correct = 0, false_pos = 0, false_neg = 0, hand_inconclusive = 0;
  int track_correct = 0;
  std::vector<double> verify_times, llr_held, llr_beside;
  rf::InHandConfig hand_cfg;

  for (int i = 0; i < opt.trials; ++i) {
    const Trial trial = makeTrial(rng, i);
    // The reference tag served at installation; the scene holds the items' tags only.
    std::vector<SimTag> tags{trial.target};
    tags.insert(tags.end(), trial.others.begin(), trial.others.end());
    channel->setTags(tags);
    channel->setOccluders(trial.occluders);
    std::vector<hw::TagRead> mine;
    double window = 0.0;
    while (window + 1e-9 < opt.max_window_s && static_cast<int>(mine.size()) < opt.min_reads) {
      auto reads = channel->readCycle(opt.cycle_s);
      if (!reads) return std::unexpected(reads.error());
      const auto more = readsOf(*reads, trial.target.epc);
      mine.insert(mine.end(), more.begin(), more.end());
      window += opt.cycle_s;
    }
    windows.push_back(window);
    reads_per_tag.push_back(static_cast<double>(mine.size()));
    const Vec3 truth = trial.target.T_W_T.translation();

    const Timed ours = timedLocalize(*localizer, mine);
    if (ours.estimate) {
      const Vec3 e = ours.estimate->p_W - truth;
      err.push_back(e.norm());
      times.push_back(ours.ms);
      cpu_times.push_back(ours.cpu_ms);
      err_scene[static_cast<std::size_t>(trial.scene)].push_back(e.norm());
      if (trial.scene != Scene::kOpen) err_occluded.push_back(e.norm());
      if (e.dot(ours.estimate->Sigma_p.ldlt().solve(e)) <= 11.34) ++consistent;
    } else {
      ++not_seen;
    }
    // The engine's fix, on fresh reads of the same placement.
    const rf::ReadPlan plan{.cycle_s = opt.cycle_s,
                            .min_reads = opt.min_reads,
                            .window_s = opt.max_window_s,
                            .confident_sigma_m = opt.confident_sigma_m,
                            .max_windows = opt.max_windows};
    const auto fix = rf::locateTag(
        *localizer, trial.target.epc, [&](double d) { return channel->readCycle(d); }, plan);
    if (fix) {
      fix_err.push_back((fix->estimate.p_W - truth).norm());
      fix_windows.push_back(fix->windows);
    } else if (fix.error().code != ErrorCode::kNotFound) {
      return std::unexpected(fix.error());
    }
    const Timed base = timedLocalize(*baseline, mine);
    if (base.estimate) {
      base_err.push_back((base.estimate->p_W - truth).norm());
      base_times.push_back(base.ms);
    } else {
      ++base_not_seen;
    }

    // Verification: the gripper closes at the item and lifts in steps; the tag is either held
    // (it moves with the tcp) or lies 5 cm beside the fingers. The gripper is metal.
    for (bool held : {true, false}) {
      const Vec3 tcp0 = truth;
      const double heading = uniform(rng, -kPi, kPi);
      const Vec3 beside = tcp0 + 0.05 * Vec3(std::cos(heading), std::sin(heading), 0.0);
      const Vec3 grip_offset(uniform(rng, -0.015, 0.015), uniform(rng, -0.015, 0.015),
                             uniform(rng, -0.01, 0.01));
      const Mat3 R_E = Eigen::AngleAxisd(kPi, Vec3::UnitX()).toRotationMatrix() *
                       Eigen::AngleAxisd(uniform(rng, -kPi, kPi), Vec3::UnitZ()).toRotationMatrix();
      const Mat3 R_tag = randomTagRotation(rng);
      std::vector<rf::TrackPoint> obs;
      std::vector<Pose> tcp_poses;
      std::vector<rf::HeldCycle> cycles;
      for (double lift : {0.0, 0.06, 0.12}) {
        const Pose T_W_E = poseAt(tcp0 + Vec3(0, 0, lift), R_E);
        const SimTag tag{trial.target.epc, poseAt(held ? Vec3(T_W_E * grip_offset) : beside, R_tag),
                         std::nullopt};
        channel->setTags({tag});
        channel->setOccluders({{poseAt(T_W_E.translation() + Vec3(0, 0, 0.08), R_E),
                                {0.04, 0.075, 0.035},
                                Material::kMetal}});
        auto cyc = channel->readCycle(opt.verify_cycle_s);
        if (!cyc) return std::unexpected(cyc.error());
        cycles.push_back({readsOf(*cyc, tag.epc), T_W_E});
        auto est = localizer->localize(cycles.back().reads);
        if (!est) continue;
        obs.push_back({est->last_seen_s, est->p_W, est->Sigma_p});
        tcp_poses.push_back(T_W_E);
      }
      ++hand_total;
      const auto t0 = std::chrono::steady_clock::now();
      const auto glrt = localizer->verifyHeld(cycles);
      verify_times.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const bool decided = glrt.has_value() && glrt->in_hand;
      if (glrt.has_value()) (held ? llr_held : llr_beside).push_back(glrt->log_likelihood_ratio);
      if (glrt.has_value() && glrt->reason.starts_with("inconclusive")) ++hand_inconclusive;
      if (decided == held) {
        ++hand_correct;
      } else if (held) {
        ++false_neg;
      } else {
        ++false_pos;
      }
      const auto track_test = rf::inHand(obs, tcp_poses, hand_cfg);
      if (track_test.in_hand == held) ++track_correct;
    }
  }

  const double median = percentile(err, 0.5);
  const double base_median = percentile(base_err, 0.5);
  nlohmann::json j;
  j["trials"] = opt.trials;
  j["seed"] = opt.seed;
  j["channel"] = opt.channel_file.empty() ? "default" : opt.channel_file;
  j["world"] = opt.world;
  if (!opt.without.empty()) j["without"] = opt.without;
  j["median_window_s"] = number(percentile(windows, 0.5));
  j["p90_window_s"] = number(percentile(windows, 0.9));
  j["calibrated_reflection_coefficient"] = cal->reflection_coefficient;
  j["median_reads_per_tag"] = number(percentile(reads_per_tag, 0.5));
  j["not_seen"] = not_seen;
  j["median_error_m"] = number(median);
  j["p90_error_m"] = number(percentile(err, 0.9));
  j["max_error_m"] = number(err.empty() ? std::nan("") : *std::max_element(err.begin(), err.end()));
  j["occluded_median_error_m"] = number(percentile(err_occluded, 0.5));
  j["median_time_ms"] = number(percentile(times, 0.5));
  j["p90_time_ms"] = number(percentile(times, 0.9));
  j["median_cpu_time_ms"] = number(percentile(cpu_times, 0.5));
  j["p90_cpu_time_ms"] = number(percentile(cpu_times, 0.9));
  j["covariance_consistency"] =
      err.empty() ? nlohmann::json() : nlohmann::json(static_cast<double>(consistent) / err.size());
  nlohmann::json scenes;
  for (std::size_t s = 0; s < 4; ++s) {
    scenes[kSceneNames[s]] = {{"trials", err_scene[s].size()},
                              {"median_error_m", number(percentile(err_scene[s], 0.5))},
                              {"p90_error_m", number(percentile(err_scene[s], 0.9))}};
  }
  j["by_scene"] = scenes;
  j["in_hand_accuracy"] = static_cast<double>(hand_correct) / hand_total;
  j["in_hand_decisions"] = hand_total;
  j["in_hand_false_positives"] = false_pos;
  j["in_hand_false_negatives"] = false_neg;
  j["in_hand_inconclusive"] = hand_inconclusive;
  j["in_hand_method"] = "likelihood ratio of held vs at rest over the lift's read cycles";
  j["in_hand_llr_held_p10"] = number(percentile(llr_held, 0.1));
  j["in_hand_llr_held_min"] = number(percentile(llr_held, 0.0));
  j["in_hand_llr_beside_p90"] = number(percentile(llr_beside, 0.9));
  j["in_hand_llr_beside_max"] = number(percentile(llr_beside, 1.0));
  j["in_hand_median_time_ms"] = number(percentile(verify_times, 0.5));
  // The per-cycle Mahalanobis test on tracked estimates (rf::inHand), for comparison.
  j["in_hand_track_test_accuracy"] = static_cast<double>(track_correct) / hand_total;
  // Estimates more than 5 cm off: a wrong ranging basin, not noise.
  const auto misses = [](const std::vector<double>& e) {
    return std::ranges::count_if(e, [](double v) { return v > 0.05; });
  };
  j["misses_over_5cm"] = misses(err);
  double windows_sum = 0.0;
  for (const double w : fix_windows) windows_sum += w;
  j["fix"] = {{"confident_sigma_m", opt.confident_sigma_m},
              {"max_windows", opt.max_windows},
              {"median_error_m", number(percentile(fix_err, 0.5))},
              {"p90_error_m", number(percentile(fix_err, 0.9))},
              {"max_error_m", number(percentile(fix_err, 1.0))},
              {"misses_over_5cm", misses(fix_err)},
              {"mean_windows",
               number(fix_windows.empty() ? std::nan("") : windows_sum / fix_windows.size())}};
  j["baseline"] = {{"name",
                    "uncalibrated: one unknown phase per tag and antenna, ranging from "
                    "the phase slope across channels"},
                   {"median_error_m", number(base_median)},
                   {"p90_error_m", number(percentile(base_err, 0.9))},
                   {"median_time_ms", number(percentile(base_times, 0.5))},
                   {"not_seen", base_not_seen}};
  // How many times smaller the median error is than the baseline's, on the same reads.
  j["baseline_ratio"] = number(base_median / median);
  return opt.json ? j.dump() : j.dump(2);
}

void addRfCommand(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RfBenchOptions>();
  auto* cmd = app.add_subcommand("rf", "RF localization accuracy, speed and in-hand verification");
  cmd->add_option("--trials", opt->trials, "number of seeded random tag placements")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", opt->seed, "seed of the placements and the channel");
  cmd->add_flag("--json", opt->json, "print one compact JSON object");
  cmd->add_option("--channel", opt->channel_file, "YAML file of RF channel parameters")
      ->check(CLI::ExistingFile);
  cmd->add_option("--world", opt->world, "ideal (the localizer's own model) or independent")
      ->capture_default_str();
  cmd->add_option("--without", opt->without,
                  "independent world: effects to switch off (multipath, cable, phase_centre, "
                  "tag_circuit, drift, coupling, surfaces, noise)")
      ->delimiter(',');
  cmd->add_option("--cycle", opt->cycle_s, "read cycle while accumulating a tag's reads, s");
  cmd->add_option("--min-reads", opt->min_reads, "reads of the target to collect before locating");
  cmd->add_option("--max-window", opt->max_window_s, "longest read window per localization, s");
  cmd->add_option("--confident-sigma", opt->confident_sigma_m,
                  "the engine's fix: rms sigma above which another window is read, m");
  cmd->add_option("--max-windows", opt->max_windows, "the engine's fix: windows at most")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--verify-cycle", opt->verify_cycle_s,
                  "read cycle per lift step of the in-hand verification, s");
  cmd->callback([opt, &exit_code]() {
    auto report = runRfBench(*opt);
    if (!report) {
      std::cerr << "rfgrasp-bench rf: " << report.error().message << "\n";
      exit_code = 1;
      return;
    }
    std::cout << *report << "\n";
    exit_code = 0;
  });
}

}  // namespace rfgrasp::bench
