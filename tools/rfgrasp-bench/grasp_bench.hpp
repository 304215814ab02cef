#pragma once
// `rfgrasp-bench grasp`: grasp-only episodes (no servoing: the camera starts above the pile) on
// seeded cluttered scenes with the target partly covered, for the grasp plugins as the daemon
// loads them (the plugin files, their weights and parameters). Prints grasp efficiency, target
// success, attempts and decide() time per plugin, against the targets of the grasping work.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::bench {

struct GraspBenchOptions {
  int trials = 20;            ///< episodes per plugin
  std::uint64_t seed = 9000;  ///< first scene seed; 9000 and up are kept for evaluation
  int max_attempts = 10;      ///< grasps per episode
  std::vector<std::string> plugins = {"grasp_rf_dqn", "grasp_color_dqn"};
  std::string config_path;  ///< the cell config (default: configs/cells/sim-default.yaml)
  std::string plugin_dir;   ///< overrides the config's plugins.dir
  bool json = false;
  bool verbose = false;  ///< one line per grasp on stderr
};

/// Runs the episodes; returns the report (a table, or JSON with options.json).
Expected<std::string> runGraspBench(const GraspBenchOptions& options);

/// Registers the `grasp` subcommand; its callback sets `exit_code`.
void addGraspCommand(CLI::App& app, int& exit_code);

}  // namespace rfgrasp::bench
