#pragma once
// The composition root's cell: from a cell config, the robot model, the hardware (the simulated
// cell unless real hardware is configured), the localizer and catalog, and the engine, wired to
// the plugin host's slots. The only place that knows which hardware it has.

#include <memory>
#include <optional>

#include "core/config/cell_config.hpp"
#include "core/engine/engine_config.hpp"
#include "core/engine/mechanical_search.hpp"
#include "daemon/plugin_host.hpp"
#include "daemon/task_service.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/scene/generator.hpp"

namespace rfgrasp::daemon {

struct Cell {
  config::CellConfig config;
  std::shared_ptr<const robot::RobotModel> robot;
  std::unique_ptr<sim::SimCell> sim;  ///< the simulated cell (empty with real hardware)
  std::unique_ptr<CellControl> control;
  std::unique_ptr<engine::MechanicalSearch> engine;
};

/// Loads the robot model of a cell config (base pose, hand-eye, acceleration limits applied).
Expected<std::shared_ptr<const robot::RobotModel>> loadRobot(const config::CellConfig& cfg);

/// The scene of a simulated cell: the config's scenario file, or a generated one (seeded).
Expected<sim::Scene> simScene(const config::CellConfig& cfg, const robot::RobotModel& robot);

/// What a composition other than the daemon's (the paper benchmark) sets instead of the config.
struct CellOverrides {
  std::optional<sim::Scene> scene;  ///< the simulated scene instead of simScene(cfg)
  /// Colour-attention baselines: the target's colour (the planner stops on it, the policy
  /// attends to it); see engine::EngineConfig::target_color.
  std::optional<geometry::Vec3> target_color;
};

/// Builds the cell. Real hardware is refused with a message: this build ships no drivers for
/// it (see the README).
Expected<std::unique_ptr<Cell>> buildCell(const config::CellConfig& cfg,
                                          std::shared_ptr<const robot::RobotModel> robot,
                                          PluginHost& plugins, const CellOverrides& overrides = {});

/// The generator's settings for a cell's scenes: the set-aside place kept clear, as a cell's
/// layout keeps it, within kSetAsideClearRadius_m (room for an item; what spans more, such as
/// an open box lifted by one wall, goes where the camera saw room for it); and the target where
/// `robot` reaches it straight from above, from the engine's approach height (reachableFromAbove),
/// and where some grasp of it keeps the arm clear of what it cannot push away
/// (graspableAmongFixed). `robot` must outlive the use of `options`.
inline constexpr double kSetAsideClearRadius_m = 0.10;
void keepCellLayout(const config::CellConfig& cfg, const robot::RobotModel& robot,
                    sim::GeneratorOptions& options);

/// Whether the tcp reaches p_W pointing down, and approach_m straight above it, at one yaw at
/// least (of 8 over half a turn: the gripper is symmetric).
bool reachableFromAbove(const robot::RobotModel& robot, const JointVector& seed_q,
                        const geometry::Vec3& p_W, double approach_m);

/// Whether some grasp of an item whose top is at top_W keeps every link of the arm (its URDF
/// collision shapes, as the simulated arm has them) clear of the fixed occluders and bins of
/// `scene`, all the way down the grasp's column from approach_m up the tool's line: 2 cm below
/// the top at its centre or 1 cm to a side, at 16 yaws over a full turn (the camera sits to one
/// side), straight down or leaning as the grasp policies lean (0.3 and 0.5 rad each way about
/// either axis). A target behind a tall wall or at the bottom of a deep bin, where every such
/// grasp drives the wrist or the forearm into a wall, is one no system could pick.
bool graspableAmongFixed(const robot::RobotModel& robot, const JointVector& seed_q,
                         const geometry::Vec3& top_W, double approach_m, const sim::Scene& scene);

/// How high above a grasp keepCellLayout's checks go up its column: above the engine's
/// approach height, since the lift after the grasp goes higher still.
double layoutColumn_m();

/// How far from the fixed occluders and bins of `scene` the best grasp of the item keeps the
/// arm: over grasps as graspableAmongFixed tries them but at a 5 x 5 grid of points 1 cm apart
/// about the top's centre (the policies grasp anywhere on the top), the largest of each one's
/// least distance between a link and a fixed body down its column, capped at beyond_m; negative
/// where every grasp drives a link into one (the least overlap); empty where the arm reaches
/// none of them. Above 0 wherever graspableAmongFixed holds (its grasps are among these). What a
/// scene leaves here is the room a grasp policy has for its own safety margin against what it saw:
/// a target whose only clear grasps pass millimetres from a wall is at the edge of what any system
/// can pick.
std::optional<double> fixedGraspClearance(const robot::RobotModel& robot, const JointVector& seed_q,
                                          const geometry::Vec3& top_W, double approach_m,
                                          const sim::Scene& scene, double beyond_m = 0.05);

/// fixedGraspClearance of an object of `scene` as keepCellLayout has the generator check a
/// target: at the object's top, from the cell's home, layoutColumn_m() up the column.
std::optional<double> objectFixedClearance(const config::CellConfig& cfg,
                                           const robot::RobotModel& robot, const sim::Scene& scene,
                                           const sim::Object& object);

/// The engine's settings for a cell (engine::engineConfig, bins from the scene when simulated).
engine::EngineConfig engineConfig(const config::CellConfig& cfg, const sim::Scene* scene);

}  // namespace rfgrasp::daemon
