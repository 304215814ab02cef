#pragma once
// `rfgrasp-bench paper`: the paper's evaluation (§VI–VII: Table I, Fig. 6, Fig. 7) on the
// simulated cell, RF-Grasp against the baseline, each trial through the daemon's composition
// and engine in a child process of its own (a crash or an overrun is that trial's failure).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "tools/rfgrasp-bench/paper_trial.hpp"

namespace rfgrasp::bench {

struct PaperBenchOptions {
  std::string suite = "table1";  ///< table1 | generalized | all
  int trials = 10;               ///< per scenario and system
  std::uint64_t seed = 9000;     ///< first seed; 9000 and up are kept for evaluation
  int jobs = 2;
  std::string out_dir = "paper-results";
  std::string scenarios_dir;          ///< run these scenario files instead of generated scenes
  std::string config_path;            ///< the cell config (default: configs/cells/sim-default.yaml)
  std::string plugin_dir;             ///< overrides the config's plugins.dir
  std::string world;                  ///< overrides the config's sim.world (ideal, independent)
  std::string occlusion = "partial";  ///< table1 targets: partial | full | both
  std::string target_region = "any";  ///< table1 targets: any (occluded region) | in-view
  double trial_timeout_s = 600.0;
  /// RF-Grasp taken apart (ablation.hpp); other than "none", RF-Grasp runs alone.
  std::string ablation = "none";
  bool json = false;  ///< print the summary as JSON on stdout
};

/// The trials of a run, in order (both systems of a scene next to each other). Baseline trials
/// on fully occluded targets are listed and marked skipped by the runner (the fairness rule).
Expected<std::vector<TrialSpec>> planTrials(const PaperBenchOptions& options);

/// Runs the benchmark; writes results.json, table1.md and fig6.png into out_dir.
Expected<std::string> runPaperBench(const PaperBenchOptions& options);

/// Registers the `paper` subcommand; its callback sets `exit_code`.
void addPaperCommand(CLI::App& app, int& exit_code);

}  // namespace rfgrasp::bench
