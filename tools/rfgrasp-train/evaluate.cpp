#include "tools/rfgrasp-train/evaluate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "sim/scene/generator.hpp"

namespace rfgrasp::train {

using geometry::Vec3;

namespace {

/// The engine's camera shift after a refusal (core/engine/mechanical_search.cpp).
constexpr double kViewShift_m = 0.08;

/// The ground-truth grasp of the oracle diagnostic: above the target's centre, the fingers
/// closing across its narrowest horizontal width (of the 16 rotations the network has).
plugin::GraspDecision oracleGrasp(const sim::Object& target, const Vec3& p_W,
                                  const dqn::PolicyParams& params) {
  const Vec3 e = sim::localHalfExtents(target.shape);
  const geometry::Mat3 R = target.T_W_O.linear();
  double best_w = 1e9, best_phi = 0.0;
  for (int k = 0; k < 16; ++k) {
    const double phi = M_PI * k / 16.0;
    const Vec3 d(std::cos(phi), std::sin(phi), 0.0);
    double w = 0.0;
    for (int i = 0; i < 3; ++i) w += e[i] * std::abs(R.col(i).dot(d));
    if (w < best_w) best_w = w, best_phi = phi;
  }
  plugin::GraspDecision d;
  const double top = sim::worldBounds(target.shape, target.T_W_O).max.z();
  d.p_W = Vec3(p_W.x(), p_W.y(), std::max(top - params.grasp_depth_m, params.min_tcp_z_m));
  d.yaw_rad = best_phi - M_PI / 2;  // the fingers close along yaw + pi/2
  return d;
}

}  // namespace

Expected<EvalResult> evaluatePolicy(const EvalConfig& config,
                                    std::shared_ptr<const robot::RobotModel> robot,
                                    plugin::GraspPolicy& policy,
                                    const std::function<void(const std::string&)>& log) {
  const TrainerConfig& tc = config.trainer;
  EvalResult res;
  std::vector<double> times_ms;
  int attempts_total = 0;
  for (std::uint64_t seed = config.first_seed;
       res.episodes < config.episodes && seed < config.first_seed + 10 * config.episodes; ++seed) {
    Expected<sim::Scene> scene = fail(ErrorCode::kInternal, "no scene");
    if (tc.scene_factory) {
      scene = tc.scene_factory(seed);
    } else {
      sim::GeneratorOptions g;
      g.kind = sim::ScenarioKind::kOcclusion;
      std::mt19937_64 pick(seed);
      g.num_occluders =
          std::uniform_int_distribution<int>(tc.min_occluders, tc.max_occluders)(pick);
      g.num_objects = std::uniform_int_distribution<int>(tc.min_objects, tc.max_objects)(pick);
      g.seed = seed;
      scene = sim::generateScenario(g);
    }
    if (!scene) continue;
    auto cell = SimGraspCell::create(std::move(*scene), robot, tc.cell, seed);
    if (!cell) continue;
    ++res.episodes;
    // The RF noise of an episode depends on its seed alone, so that an episode reads the same
    // whatever the episodes before it did (and runs alone the same with --seed S --trials 1).
    std::mt19937_64 rng(seed ^ 0x5246u);
    int attempts = 0, refusals = 0;
    bool got = false;
    std::vector<plugin::TriedGrasp> failed;  // as the engine keeps it (GraspRequest::failed)
    while (attempts < config.max_attempts && !(*cell)->ended()) {
      const auto p = (*cell)->targetPosition();
      if (!p) break;
      std::normal_distribution<double> noise(0.0, tc.rf_sigma_m);
      const Vec3 p_rf = *p + Vec3(noise(rng), noise(rng), 0.0);
      // As the engine does: after each refusal the camera looks down from kViewShift_m beside
      // the target, a quarter turn further round each time.
      Vec3 shift = Vec3::Zero();
      if (refusals > 0) {
        const double a = (refusals - 1) * M_PI / 2;
        shift = kViewShift_m * Vec3(std::cos(a), std::sin(a), 0.0);
      }
      auto maps = (*cell)->observe(p_rf, shift);
      if (!maps) return std::unexpected(maps.error());
      const sim::Object* target = (*cell)->scene().findObject((*cell)->scene().targets.front());
      if (target == nullptr) break;
      plugin::GraspDecision d;
      if (config.oracle) {
        d = oracleGrasp(*target, *p, tc.policy);
      } else {
        plugin::GraspRequest req;
        req.maps = &*maps;
        req.tag.seen = true;
        req.tag.p_W = p_rf;
        req.tag.Sigma_p = geometry::Mat3::Identity() * tc.rf_sigma_m * tc.rf_sigma_m;
        req.target_color = Vec3(target->color.r, target->color.g, target->color.b);
        req.failed = failed;
        const auto t0 = std::chrono::steady_clock::now();
        auto decided = policy.decide(req);
        times_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        if (!decided) {
          // The engine counts a refusal as an attempt and decides again from another view.
          ++res.refusals;
          ++refusals;
          ++attempts;
          if (log) {
            log(fmt::format("seed {} attempt {}: the policy refused: {}", seed, attempts,
                            decided.error().message));
          }
          continue;
        }
        d = *decided;
      }
      auto out = (*cell)->execute(d);
      if (!out) return std::unexpected(out.error());
      ++attempts;
      ++res.grasps;
      if (out->held) {
        ++res.successful_grasps;
        // As the engine: the scene changed, but what proved immovable stays so.
        std::erase_if(failed, [](const plugin::TriedGrasp& t) { return !t.immovable; });
      } else {
        failed.push_back({d.p_W, d.yaw_rad, out->lift_blocked});
      }
      if (out->target) got = true;
      if (log) {
        log(
            fmt::format("seed {} attempt {}: {} (q {:+.3f}, yaw {:.0f} deg, at {:.3f} {:.3f} "
                        "{:.3f}){}",
                        seed, attempts,
                        out->target ? "target" : (out->held ? "other: " + *out->held : "nothing"),
                        d.q_value, d.yaw_rad * 180 / M_PI, d.p_W.x(), d.p_W.y(), d.p_W.z(),
                        out->note.empty() ? "" : " [" + out->note + "]"));
      }
    }
    if (got) ++res.targets;
    attempts_total += attempts;
  }
  if (res.episodes == 0) return fail(ErrorCode::kInternal, "no evaluation scene could be built");
  res.grasp_efficiency = res.grasps ? static_cast<double>(res.successful_grasps) / res.grasps : 0;
  res.target_success_rate = static_cast<double>(res.targets) / res.episodes;
  res.attempts_mean = static_cast<double>(attempts_total) / res.episodes;
  if (!times_ms.empty()) {
    std::nth_element(times_ms.begin(), times_ms.begin() + times_ms.size() / 2, times_ms.end());
    res.inference_ms_median = times_ms[times_ms.size() / 2];
  }
  return res;
}

Expected<EvalResult> evaluate(const EvalConfig& config,
                              std::shared_ptr<const robot::RobotModel> robot,
                              const std::function<void(const std::string&)>& log) {
  auto net = config.untrained ? dqn::QNetwork::create(config.trainer.seed)
                              : dqn::QNetwork::load(config.weights);
  if (!net) return std::unexpected(net.error());
  dqn::DqnGraspPolicy policy(config.trainer.attention, config.weights);
  plugin::GraspContext context;
  context.robot = robot;
  context.seed = config.trainer.seed;
  policy.configure(context, config.trainer.policy, std::move(*net));
  return evaluatePolicy(config, std::move(robot), policy, log);
}

}  // namespace rfgrasp::train
