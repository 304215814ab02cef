#pragma once
#include <CLI/CLI.hpp>

namespace rfgrasp::bench {
/// `rfgrasp-bench mapping [--json] [--frames N] [--seed S] [--voxel M] [--stride K]`: the world
/// model benchmark of core/mapping/bench (integration, regions, accuracy, EDT queries).
void addMappingCommand(CLI::App& app, int& exit_code);
}  // namespace rfgrasp::bench
