#pragma once
// The composition root's cell: from a cell config, the robot model, the hardware (the simulated
// cell unless real hardware is configured), the localizer and catalog, and the engine, wired to
// the plugin host's slots. The only place that knows which hardware it has.

#include <memory>
#include <optional>

#include "core/config/cell_config.hpp"
#include "core/engine/engine_config.hpp"
#include "core/engine/mechanical_search.hpp"
#include "daemon/devices.hpp"
#include "daemon/latest_frame.hpp"
#include "daemon/plugin_host.hpp"
#include "daemon/task_service.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/scene/generator.hpp"
#include "sim/world/graspability.hpp"

namespace rfgrasp::daemon {

struct Cell {
  config::CellConfig config;
  std::shared_ptr<const robot::RobotModel> robot;
  /// The simulated cell: all of it, or with emulated devices what their emulators and the
  /// camera and reader run on.
  std::unique_ptr<sim::SimCell> sim;
  Devices devices;  ///< the real arm and gripper drivers (and their emulators), if real
  std::unique_ptr<CellControl> control;
  /// The camera the engine captures with: camera() keeping its newest frame (buildCell).
  std::unique_ptr<LatestFrameCamera> frames;
  std::unique_ptr<engine::MechanicalSearch> engine;
  engine::EngineConfig engine_config;  ///< the engine's settings (its bins among them)
  std::vector<std::string> classes;    ///< the class catalog's classes, each once

  /// The devices the engine drives: the real drivers on a real cell, else the simulated ones
  /// (after openDevices).
  [[nodiscard]] hw::Arm& arm();
  [[nodiscard]] hw::Gripper& gripper();
  [[nodiscard]] hw::Camera& camera();
  [[nodiscard]] hw::RfReader& reader();
};

/// The scene of a simulated cell: the config's scenario file, or a generated one (seeded).
Expected<sim::Scene> simScene(const config::CellConfig& cfg, const robot::RobotModel& robot);

/// What a composition other than the daemon's (the paper benchmark) sets instead of the config.
struct CellOverrides {
  std::optional<sim::Scene> scene;  ///< the simulated scene instead of simScene(cfg)
  /// Colour-attention baselines: the target's colour (the planner stops on it, the policy
  /// attends to it); see engine::EngineConfig::target_color.
  std::optional<geometry::Vec3> target_color;
  /// The paper's baseline: engine::EngineConfig::Guidance::kColor, no RF in its run.
  bool color_guided = false;
  /// Prints on the simulated table (sim::SimCellOptions::decals), e.g. a calibration board.
  std::vector<sim::RenderPrimitive> decals;
};

/// The devices of a cell without its engine (what buildCell starts from, and what the
/// calibration tools drive): the simulated cell, or the real drivers (with `emulator:`, against
/// the simulated cell's protocol emulators). Errors name the device and what failed.
Expected<std::unique_ptr<Cell>> openDevices(const config::CellConfig& cfg,
                                            std::shared_ptr<const robot::RobotModel> robot,
                                            const CellOverrides& overrides = {});

/// Builds the cell: the simulated one, or a real one from its drivers (with `emulator:`, the
/// drivers against the simulated cell's protocol emulators; see the README).
Expected<std::unique_ptr<Cell>> buildCell(const config::CellConfig& cfg,
                                          std::shared_ptr<const robot::RobotModel> robot,
                                          PluginHost& plugins, const CellOverrides& overrides = {});

/// What the scene generator keeps of this cell's layout (sim::keepCellLayout): its home, the
/// engine's set-aside place, and the engine's approach height plus 5 cm as the grasp column.
sim::CellLayout cellLayout(const config::CellConfig& cfg);

/// The engine's settings for a cell (engine::engineConfig; a simulated cell whose config lists no
/// bins takes its scene's).
engine::EngineConfig engineConfig(const config::CellConfig& cfg, const sim::Scene* scene);

}  // namespace rfgrasp::daemon
