#include "tools/rfgrasp-bench/grasp_bench.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/config/cell_config.hpp"
#include "core/engine/engine_config.hpp"
#include "plugins/loader/plugin_library.hpp"
#include "tools/rfgrasp-bench/bench_cell_config.hpp"
#include "tools/rfgrasp-bench/command_output.hpp"
#include "tools/rfgrasp-train/evaluate.hpp"

namespace rfgrasp::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct PluginRun {
  std::string name, version, weights;
  train::EvalResult result;
  double wall_s = 0.0;
};

// The grasping targets (RF policy): efficiency >= 0.80, target success >= 0.95, decide() within
// 150 ms for 16 rotations on 2 cores. The colour baseline is reported without targets.
std::string verdict(bool rf, bool met) { return rf ? (met ? "met" : "not met") : "-"; }

}  // namespace

Expected<std::string> runGraspBench(const GraspBenchOptions& o) {
  if (o.trials < 1) return fail(ErrorCode::kInvalidArgument, "--trials must be at least 1");
  if (o.max_attempts < 1) {
    return fail(ErrorCode::kInvalidArgument, "--max-attempts must be at least 1");
  }
  auto cfg = loadBenchCellConfig(o.config_path, o.plugin_dir);
  if (!cfg) return std::unexpected(cfg.error());
  auto robot = engine::loadRobot(*cfg);
  if (!robot) return std::unexpected(robot.error());

  std::vector<PluginRun> runs;
  for (const std::string& name : o.plugins) {
    const fs::path so = fs::path(cfg->plugins.dir) / ("lib" + name + ".so");
    auto lib = plugin::PluginLibrary::open(so.string(), RFGRASP_PLUGIN_GRASP_POLICY);
    if (!lib) {
      return std::unexpected(lib.error().withContext(
          fmt::format("plugin {} (build the plugins, or pass --plugin-dir)", so.string())));
    }
    auto policy = (*lib)->createGraspPolicy();
    if (!policy) return std::unexpected(policy.error());
    // The configured parameters for the configured plugin; where the weights folder lacks a
    // plugin's own weights (the colour baseline's, in an older folder), it reads the RF ones.
    std::string params = name == cfg->plugins.grasp_policy.name
                             ? cfg->plugins.grasp_policy.params_yaml
                             : std::string("{}");
    std::string weights = name + ".pt";
    std::error_code ec;
    if (!fs::exists(fs::path(cfg->plugins.data_dir) / weights, ec) &&
        (params.empty() || params == "{}")) {
      weights = "grasp_rf_dqn.pt";
      params = "{weights: grasp_rf_dqn.pt}";
    }
    plugin::GraspContext ctx;
    ctx.robot = *robot;
    ctx.data_dir = cfg->plugins.data_dir;
    ctx.seed = o.seed;
    if (auto ok = (*policy)->configure(ctx, params); !ok) {
      return std::unexpected(ok.error().withContext(name + ": configure"));
    }
    train::EvalConfig ec_cfg;
    ec_cfg.episodes = o.trials;
    ec_cfg.first_seed = o.seed;
    ec_cfg.max_attempts = o.max_attempts;
    PluginRun run;
    run.name = name;
    run.version = (*lib)->info().version;
    run.weights = weights;
    const auto t0 = std::chrono::steady_clock::now();
    auto r = train::evaluatePolicy(ec_cfg, *robot, **policy, [&](const std::string& line) {
      if (o.verbose) std::cerr << name << ": " << line << "\n";
    });
    if (!r) return std::unexpected(r.error().withContext(name));
    run.result = *r;
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    runs.push_back(std::move(run));
  }

  if (o.json) {
    json out = {{"seed", o.seed}, {"trials", o.trials}, {"max_attempts", o.max_attempts}};
    for (const PluginRun& r : runs) {
      const train::EvalResult& e = r.result;
      out["plugins"][r.name] = {{"version", r.version},
                                {"weights", r.weights},
                                {"episodes", e.episodes},
                                {"grasps", e.grasps},
                                {"successful_grasps", e.successful_grasps},
                                {"targets", e.targets},
                                {"refusals", e.refusals},
                                {"grasp_efficiency", e.grasp_efficiency},
                                {"target_success_rate", e.target_success_rate},
                                {"attempts_mean", e.attempts_mean},
                                {"inference_ms_median", e.inference_ms_median},
                                {"wall_s", r.wall_s}};
    }
    return out.dump(2);
  }
  std::string s = fmt::format(
      "grasp-only episodes: seeds {}..{}, at most {} attempts each\n\n"
      "| plugin | grasp_efficiency | target_success_rate | attempts_mean | inference_ms_median "
      "| refusals | wall |\n|---|---|---|---|---|---|---|\n",
      o.seed, o.seed + o.trials - 1, o.max_attempts);
  for (const PluginRun& r : runs) {
    const train::EvalResult& e = r.result;
    const bool rf = r.name == "grasp_rf_dqn";
    s += fmt::format(
        "| {} {} | {:.3f} ({}/{}) {} | {:.2f} ({}/{}) {} | {:.2f} | {:.1f} {} | {} | {:.0f} s |\n",
        r.name, r.version, e.grasp_efficiency, e.successful_grasps, e.grasps,
        verdict(rf, e.grasp_efficiency >= 0.80), e.target_success_rate, e.targets, e.episodes,
        verdict(rf, e.target_success_rate >= 0.95), e.attempts_mean, e.inference_ms_median,
        verdict(rf, e.inference_ms_median <= 150.0), e.refusals, r.wall_s);
  }
  s += "\nTargets (grasp_rf_dqn): efficiency >= 0.80, target success >= 0.95, inference <= 150 ms. "
       "A refusal (no grasp near the target was safe to execute) is an attempt that executes "
       "nothing; the next decision looks from 8 cm beside the target, as the engine does.\n";
  return s;
}

void addGraspCommand(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<GraspBenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "grasp", "grasp-only episodes for the grasp plugins: efficiency, target success, time");
  cmd->add_option("--trials", opts->trials, "episodes per plugin")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "first scene seed (9000 and up: evaluation seeds)")
      ->capture_default_str();
  cmd->add_option("--max-attempts", opts->max_attempts,
                  "attempts (grasps and refusals) per episode")
      ->capture_default_str();
  cmd->add_option("--plugin", opts->plugins, "grasp plugins to run (repeatable)")
      ->capture_default_str();
  cmd->add_option("--config", opts->config_path, "the cell config (default: sim-default.yaml)");
  cmd->add_option("--plugin-dir", opts->plugin_dir, "where the plugin builds are");
  cmd->add_flag("--json", opts->json, "print the results as JSON");
  cmd->add_flag("--verbose", opts->verbose, "one line per grasp on stderr");
  cmd->callback([opts, &exit_code] { printReport("grasp", runGraspBench(*opts), exit_code); });
}

}  // namespace rfgrasp::bench
