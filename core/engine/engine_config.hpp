#pragma once
// The engine's settings from a cell config: what the daemon, the benchmark and the engine's
// tests all build the engine with.

#include "core/config/cell_config.hpp"
#include "core/engine/mechanical_search.hpp"

namespace rfgrasp::engine {

/// Home, workspace, table, map, RF read plan, contact recoveries, bins, set-aside place and the
/// engine: section's motion and grasp settings of `cfg` (a simulated cell whose config lists no
/// bins takes its scene's: the composition adds them).
EngineConfig engineConfig(const config::CellConfig& cfg);

/// Where the engine sets aside what it lifts by mistake: workspace.set_aside_p_W, or else the
/// table's far corner from the bins, 10 cm in from the workspace's edges.
geometry::Vec3 setAsidePlace(const config::CellConfig& cfg);

}  // namespace rfgrasp::engine
