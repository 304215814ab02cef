#pragma once
// The engine's settings from a cell config: what the daemon, the benchmark and the engine's
// tests all build the engine with.

#include "core/config/cell_config.hpp"
#include "core/engine/mechanical_search.hpp"

namespace rfgrasp::engine {

/// Home, workspace, table, map, RF read plan, contact recoveries and set-aside place of `cfg`;
/// no bins (the composition adds its cell's: the simulated scene's when simulated).
EngineConfig engineConfig(const config::CellConfig& cfg);

/// Where the engine sets aside what it lifts by mistake: the table's far corner from the bins,
/// 10 cm in from the workspace's edges.
geometry::Vec3 setAsidePlace(const config::CellConfig& cfg);

}  // namespace rfgrasp::engine
