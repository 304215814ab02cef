#include "tools/rfgrasp-bench/paper_trial.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "api/codecs.hpp"
#include "api/event_codecs.hpp"
#include "core/rf/epc.hpp"
#include "daemon/cell.hpp"
#include "daemon/plugin_host.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/scene/scenario_yaml.hpp"

namespace rfgrasp::bench {

namespace fs = std::filesystem;
using nlohmann::json;

const char* toString(System system) { return system == System::kRfGrasp ? "rf_grasp" : "baseline"; }
const char* displayName(System system) {
  return system == System::kRfGrasp ? "RF-Grasp" : "Baseline";
}

Expected<sim::Scene> trialScene(const TrialSpec& spec, const TrialEnvironment& env) {
  if (!spec.scenario_file.empty()) return sim::loadScenarioFile(spec.scenario_file);
  sim::GeneratorOptions g;
  g.kind = spec.kind;
  g.num_occluders = spec.kind == sim::ScenarioKind::kOcclusion ? spec.m : 0;
  g.num_objects = spec.kind == sim::ScenarioKind::kOcclusion ? spec.n : 0;
  g.occlusion = spec.occlusion;
  g.seed = spec.seed;
  g.target_region = spec.target_region;
  // The paper's occluders are cardboard boxes: visual occlusions that RF sees through. A target
  // inside a metal bin has no reads at all, which is not what Table I measures.
  g.metal_occluders = false;
  g.intrinsics = env.cell.camera.intrinsics;
  const auto robot = env.robot;
  g.camera_pose = [robot](const JointVector& q) { return robot->cameraPose(q); };
  sim::keepCellLayout(daemon::cellLayout(env.cell), *env.robot, g);
  auto scene = sim::generateScenario(g);
  if (!scene) return std::unexpected(scene.error().withContext(spec.scenario));
  return scene;
}

namespace {

// A target dropped into the bin may still be falling when the task ends: up to this far above
// the rim, over the bin's footprint, it is in.
constexpr double kInBinAbove_m = 0.25;

// The task's phases and events, one line each, into the trial's log (its stdout).
class LogObserver final : public engine::TaskObserver {
 public:
  void onPhase(engine::Phase phase) override {
    std::fprintf(stdout, "phase %s\n", engine::toString(phase));
    std::fflush(stdout);
  }
  void onEvent(const engine::Event& event) override {
    std::fprintf(stdout, "event %s %s\n", engine::eventType(event),
                 api::dumpJson(api::toJson(event)).c_str());
    std::fflush(stdout);
  }
};

Expected<std::string> tagHex(const sim::Scene& scene, const std::string& object_name) {
  const sim::Object* o = scene.findObject(object_name);
  if (o == nullptr || !o->tag) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("scene '{}': target '{}' is not a tagged object", scene.name, object_name));
  }
  return o->tag->epc_hex;
}

// A sort needs its class in the catalog: one GTIN rule for the targets' product, written to a
// catalog file the cell loads like any other.
Expected<std::string> writeSortCatalog(const sim::Scene& scene, const std::string& dir,
                                       const std::string& class_name) {
  auto hex = tagHex(scene, scene.targets.front());
  if (!hex) return std::unexpected(hex.error());
  auto epc = rf::parseEpcHex(*hex);
  if (!epc) return std::unexpected(epc.error());
  auto sgtin = rf::decodeSgtin96(*epc);
  if (!sgtin) return std::unexpected(sgtin.error().withContext("sort target's EPC"));
  const std::string path = (fs::path(dir) / "catalog.yaml").string();
  std::ofstream out(path);
  out << fmt::format("classes:\n  - {{name: {}, gtin: \"{}\"}}\n", class_name, sgtin->gtin14());
  if (!out) return fail(ErrorCode::kIo, "cannot write " + path);
  return path;
}

}  // namespace

InBin targetsInBin(const sim::Occluder& bin, const sim::GroundTruth& truth,
                   const std::vector<std::string>& names) {
  InBin out;
  const geometry::Pose T_O_W = bin.T_W_O.inverse();
  for (const std::string& name : names) {
    const auto body =
        std::ranges::find_if(truth.bodies, [&](const sim::BodyState& b) { return b.name == name; });
    if (body == truth.bodies.end()) {
      if (out.outside.empty()) out.outside = fmt::format("'{}' is not in the world", name);
      continue;
    }
    const geometry::Vec3 p_W = body->T_W_B.translation();
    const geometry::Vec3 p_O = T_O_W * p_W;
    if (std::abs(p_O.x()) < 0.5 * bin.size_m.x() && std::abs(p_O.y()) < 0.5 * bin.size_m.y() &&
        p_O.z() > 0.0 && p_O.z() < bin.size_m.z() + kInBinAbove_m) {
      ++out.count;
    } else if (out.outside.empty()) {
      out.outside = fmt::format("'{}' lies at [{:.3f} {:.3f} {:.3f}], not in bin '{}'", name,
                                p_W.x(), p_W.y(), p_W.z(), bin.name);
    }
  }
  return out;
}

TrialResult runTrial(const TrialSpec& spec, const TrialEnvironment& env) {
  const auto t0 = std::chrono::steady_clock::now();
  TrialResult res;
  res.spec = spec;
  const auto finish = [&](std::string state, std::string reason) {
    res.state = std::move(state);
    res.failure_reason = std::move(reason);
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };
  auto scene = trialScene(spec, env);
  if (!scene) return finish("error", scene.error().message);
  if (scene->targets.empty()) return finish("error", "the scene names no target");
  // The room the scene leaves a grasp of its targets: the least over them; none where one of
  // them has no grasp in reach.
  std::optional<double> room = std::numeric_limits<double>::infinity();
  for (const std::string& name : scene->targets) {
    const sim::Object* t = scene->findObject(name);
    const auto c =
        t ? sim::objectFixedClearance(daemon::cellLayout(env.cell), *env.robot, *scene, *t)
          : std::optional<double>{};
    if (!c) {
      room.reset();
      break;
    }
    room = std::min(*room, *c);
  }
  if (room && std::isfinite(*room)) res.target_clearance_m = room;

  config::CellConfig cfg = env.cell;
  cfg.sim_seed = spec.seed;
  cfg.scenario_path.clear();
  std::optional<geometry::Vec3> target_color;
  if (spec.system == System::kBaseline) {
    // The baseline of §VI: GBSP without RF, and a DQN with colour attention that knows the
    // target's (unique) colour, not its tag.
    cfg.plugins.planner.name = "planner_gbsp";
    cfg.plugins.grasp_policy.name = "grasp_color_dqn";
    // Its own colour-trained weights (plugins/grasp_rf_dqn/weights/README.md); where a weights
    // folder lacks them, the same network shape trained with RF attention stands in.
    std::error_code exists_ec;
    if (!fs::exists(fs::path(cfg.plugins.data_dir) / "grasp_color_dqn.pt", exists_ec)) {
      cfg.plugins.grasp_policy.params_yaml = "{weights: grasp_rf_dqn.pt}";
    }
    if (const sim::Object* t = scene->findObject(scene->targets.front())) {
      target_color = geometry::Vec3(t->color.r, t->color.g, t->color.b);
    }
  } else {
    cfg.plugins.planner.name = "planner_rf_gbsp";
    cfg.plugins.grasp_policy.name = "grasp_rf_dqn";
  }

  engine::TaskSpec task;
  const bool sort = scene->task == sim::TaskKind::kSort;
  res.targets = sort ? static_cast<int>(scene->targets.size()) : 1;
  std::error_code ec;
  fs::create_directories(env.work_dir, ec);
  // The trial's scene as run: `--scenarios` on its folder runs it again.
  {
    const std::string path = (fs::path(env.work_dir) / "scene.yaml").string();
    std::ofstream out(path);
    out << sim::toYaml(*scene);
    if (!out) return finish("error", "cannot write " + path);
  }
  if (sort) {
    task.kind = engine::TaskKind::kSort;
    task.class_name = "sort_target";
    auto catalog = writeSortCatalog(*scene, env.work_dir, task.class_name);
    if (!catalog) return finish("error", catalog.error().message);
    cfg.rf.catalog_path = *catalog;
  } else {
    task.kind = engine::TaskKind::kRetrieve;
    auto hex = tagHex(*scene, scene->targets.front());
    if (!hex) return finish("error", hex.error().message);
    task.epc_hex = *hex;
  }

  daemon::PluginHost plugins(
      env.robot, daemon::pluginHostOptions(cfg, (fs::path(env.work_dir) / "plugins").string()),
      nullptr);
  if (auto ok = plugins.loadConfigured(); !ok) return finish("error", ok.error().message);
  daemon::CellOverrides overrides;
  overrides.scene = *scene;
  overrides.target_color = target_color;
  overrides.color_guided = spec.system == System::kBaseline;
  auto cell = daemon::buildCell(cfg, env.robot, plugins, overrides);
  if (!cell) return finish("error", cell.error().message);

  LogObserver observer;
  const std::atomic<bool> cancel{false};
  const engine::TaskReport report = (*cell)->engine->run(task, observer, cancel);
  res.traveled_m = report.traveled_m;
  res.traveled_until_grasp_m = report.traveled_until_grasp_m;
  res.exploration_m = report.exploration_m;
  res.until_grasp = report.until_grasp;
  res.grasp_attempts = report.grasp_attempts;
  res.grasp_successes = report.grasp_successes;
  res.grasps_lifted = report.grasps_lifted;
  for (const engine::PhaseRecord& p : report.phases) {
    if (p.phase == engine::Phase::kGrasping) res.explored = true;
  }
  for (const engine::ItemReport& item : report.items) {
    if (item.placed) ++res.targets_placed;
  }
  const bool reported =
      report.state == engine::TaskState::kSucceeded && res.targets_placed >= res.targets;
  // The engine's word is checked against the simulator's truth: a target counts where it lies
  // in the bin the task puts it in (the cell's first), not where the task believes it put it (a
  // grasp can lift the box a target lies in, and RF then takes the box for the target).
  std::string reason = report.failure_reason;
  if ((*cell)->sim && !scene->place_bins.empty()) {
    const InBin in =
        targetsInBin(scene->place_bins.front(), (*cell)->sim->groundTruth(),
                     sort ? scene->targets : std::vector<std::string>{scene->targets.front()});
    res.targets_in_bin = in.count;
    if (reported && res.targets_in_bin < res.targets) {
      reason = fmt::format("the task reported {} placed, but the simulator says otherwise: {}",
                           sort ? "every target" : "the target", in.outside);
    }
  } else {
    res.targets_in_bin = res.targets_placed;
  }
  res.succeeded = reported && res.targets_in_bin >= res.targets;
  return finish(engine::toString(report.state), reason);
}

json toJson(const TrialResult& r) {
  const TrialSpec& s = r.spec;
  json j = {{"index", s.index},
            {"suite", s.suite},
            {"scenario", s.scenario},
            {"system", toString(s.system)},
            {"seed", s.seed},
            {"kind", sim::toString(s.kind)},
            {"occlusion", s.occlusion == sim::TargetOcclusion::kFull ? "full" : "partial"},
            {"target_region", s.target_region == sim::TargetRegion::kInView ? "in-view" : "any"},
            {"skipped", r.skipped},
            {"succeeded", r.succeeded},
            {"state", r.state},
            {"failure_reason", r.failure_reason},
            {"traveled_m", r.traveled_until_grasp_m},
            {"traveled_total_m", r.traveled_m},
            {"exploration_m", r.exploration_m},
            {"until_grasp", api::toJson(r.until_grasp)},
            {"attempts", r.grasp_attempts},
            {"successful_grasps", r.grasps_lifted},
            {"target_grasps", r.grasp_successes},
            {"explored", r.explored},
            {"targets", r.targets},
            {"targets_placed", r.targets_placed},
            {"targets_in_bin", r.targets_in_bin},
            {"wall_s", r.wall_s}};
  if (s.m >= 0) j["m"] = s.m, j["n"] = s.n;
  if (!s.scenario_file.empty()) j["scenario_file"] = s.scenario_file;
  if (r.skipped) j["skip_reason"] = r.skip_reason;
  j["target_clearance_m"] = r.target_clearance_m ? json(*r.target_clearance_m) : json(nullptr);
  return j;
}

Expected<TrialResult> trialFromJson(const json& j) {
  try {
    TrialResult r;
    TrialSpec& s = r.spec;
    s.index = j.at("index").get<int>();
    s.suite = j.at("suite").get<std::string>();
    s.scenario = j.at("scenario").get<std::string>();
    s.system =
        j.at("system").get<std::string>() == "baseline" ? System::kBaseline : System::kRfGrasp;
    s.seed = j.at("seed").get<std::uint64_t>();
    if (auto k = sim::scenarioKindFromString(j.at("kind").get<std::string>())) s.kind = *k;
    s.occlusion = j.at("occlusion").get<std::string>() == "full" ? sim::TargetOcclusion::kFull
                                                                 : sim::TargetOcclusion::kPartial;
    s.target_region = j.value("target_region", "any") == "in-view"
                          ? sim::TargetRegion::kInView
                          : sim::TargetRegion::kAnyOccluded;
    s.m = j.value("m", -1);
    s.n = j.value("n", 0);
    s.scenario_file = j.value("scenario_file", "");
    r.skipped = j.at("skipped").get<bool>();
    r.skip_reason = j.value("skip_reason", "");
    r.succeeded = j.at("succeeded").get<bool>();
    r.state = j.at("state").get<std::string>();
    r.failure_reason = j.at("failure_reason").get<std::string>();
    r.traveled_until_grasp_m = j.at("traveled_m").get<double>();
    r.traveled_m = j.at("traveled_total_m").get<double>();
    r.exploration_m = j.at("exploration_m").get<double>();
    r.until_grasp = api::travelBreakdownFromJson(j.value("until_grasp", json::object()));
    r.grasp_attempts = j.at("attempts").get<int>();
    r.grasps_lifted = j.at("successful_grasps").get<int>();
    r.grasp_successes = j.at("target_grasps").get<int>();
    r.explored = j.at("explored").get<bool>();
    r.targets = j.at("targets").get<int>();
    r.targets_placed = j.at("targets_placed").get<int>();
    r.targets_in_bin = j.value("targets_in_bin", r.targets_placed);
    r.wall_s = j.at("wall_s").get<double>();
    if (const auto c = j.find("target_clearance_m"); c != j.end() && c->is_number()) {
      r.target_clearance_m = c->get<double>();
    }
    return r;
  } catch (const json::exception& e) {
    return fail(ErrorCode::kInvalidArgument, fmt::format("a trial record: {}", e.what()));
  }
}

}  // namespace rfgrasp::bench
