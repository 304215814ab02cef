#pragma once
// The engine's settings from a cell config: what the daemon, the benchmark and the engine's
// tests all build the engine with.

#include <memory>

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

/// The robot model of a cell config: base pose, hand-eye and acceleration limits applied, the
/// home checked against the joint limits (an error names robot.home_q_rad).
Expected<std::shared_ptr<const robot::RobotModel>> loadRobot(const config::CellConfig& cfg);

/// The config's reference tags; an EPC that does not parse names rf.reference_tags.
Expected<std::vector<rf::ReferenceTag>> referenceTags(const config::CellConfig& cfg);

/// The localizer for `reader`'s antennas. With a stored calibration (the calibration file's rf)
/// it uses those offsets; else, where the config lists reference tags, it is calibrated from
/// them (an installation step: the caller takes the tags away after); else it fits per-tag
/// offsets.
Expected<rf::Localizer> localizerFor(const config::CellConfig& cfg, hw::RfReader& reader);

}  // namespace rfgrasp::engine
