#pragma once
// The simulated cell behind the hardware interfaces: one physics world (sim/world), one
// renderer (sim/render) and one RF channel (sim/rf), seen through hw::Arm, hw::Gripper,
// hw::Camera and hw::RfReader exactly as the real drivers are. Nothing above core/hw can tell
// which it has.
//
// Thread safety: every device call locks the cell, so the engine's thread and the daemon's
// request threads may call in parallel; Arm::stop() does not wait for the lock (it halts a
// motion in progress at once).

#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/config/cell_config.hpp"
#include "core/hw/interfaces.hpp"
#include "core/robot/robot_model.hpp"
#include "sim/drivers/calibration_errors.hpp"
#include "sim/render/renderer.hpp"
#include "sim/rf/channel_config.hpp"
#include "sim/rf/independent_channel.hpp"
#include "sim/rf/rf_channel.hpp"
#include "sim/scene/scene.hpp"
#include "sim/world/world.hpp"

namespace rfgrasp::sim {

struct SimCellOptions {
  WorldOptions world;
  RenderOptions render;
  RfChannelConfig rf = RfChannelConfig::defaults();
  /// Which RF channel the cell reads through (config::CellConfig::SimWorld): the ideal one
  /// (`rf`) or the independent one (`independent_rf`).
  bool independent_rf_world = false;
  IndependentRfConfig independent_rf = IndependentRfConfig::defaults();
  hw::CameraIntrinsics intrinsics;
  std::uint64_t seed = 1;
  /// Fixed tags at known places that calibrate the reader's antennas (EPC hex, p_W); they are
  /// in the RF channel only (posts an installer sets up) until removeReferenceTags().
  std::vector<std::pair<std::string, Vec3>> reference_tags;
  /// Robotiq 2F-85 ranges; commands outside them are refused with the range in the message.
  double gripper_min_force_n = 20.0, gripper_max_force_n = 235.0;
  double gripper_min_speed_m_s = 0.02, gripper_max_speed_m_s = 0.15;
  /// Device faults after so many uses once startFaultPlan() is called (-1: never).
  config::CellConfig::SimFaults faults;
  /// Prints lying on the table that the camera sees (a calibration board): render geometry
  /// only, with no mass and no effect on the RF channel.
  std::vector<RenderPrimitive> decals;
  /// How the installation differs from what the robot model and the antennas above say
  /// (config::CellConfig::sim_independent_sensors); empty: exactly as they say. Set, the
  /// camera renders from its true mount, the arm stands at q - encoder offset while it reports
  /// q, the RF channel has its antennas at their true poses, and the reader reports the
  /// configured ones.
  std::optional<CalibrationErrors> calibration_errors;
};

/// The cell's options from its config: camera intrinsics, RF antenna poses and channel plan,
/// and the world it runs (sim.world: the independent one reads through IndependentRfChannel,
/// with the config's antennas on cables of 2 to 6 m, and grasps by friction; its sensors render
/// depth with stereo noise and holes, and carry calibration errors drawn from sim.seed).
SimCellOptions simCellOptions(const config::CellConfig& cell);

/// `cell` with the scene's place bins where it lists none (config::WorkspaceConfig::bins): each
/// bin's drop point above its centre, 12 cm over its rim; the first is the default.
config::CellConfig withSceneBins(config::CellConfig cell, const Scene& scene);

/// Ground truth of the simulated cell, for benchmarks and tests only (perception never sees it).
struct GroundTruth {
  std::vector<TagState> tags;
  std::optional<std::string> held_group;
  std::vector<BodyState> bodies;
};

class SimCell {
 public:
  static Expected<std::unique_ptr<SimCell>> create(const Scene& scene,
                                                   const robot::RobotModel& robot,
                                                   const SimCellOptions& options);
  ~SimCell();
  SimCell(const SimCell&) = delete;
  SimCell& operator=(const SimCell&) = delete;

  hw::Arm& arm();
  hw::Gripper& gripper();
  hw::Camera& camera();
  hw::RfReader& rfReader();

  // For protocol emulators, which run a controller's servo loop on the simulated arm.
  /// World::servoArm under the cell's lock.
  Expected<hw::JointState> servoArm(const JointVector& q_target, double period_s);
  /// An emergency stop: the arm stops at once and stays faulted (kEmergencyStop) until reset.
  void emergencyStop(const std::string& reason);
  [[nodiscard]] const robot::RobotModel& robot() const;

  // Fault injection: what a real cell can suffer, so that the layers above can be tested.
  void setCameraFailed(bool failed);
  /// Starts counting uses toward SimCellOptions::faults (the composition calls it once the
  /// cell serves, after calibration).
  void startFaultPlan();
  void setReaderFailed(bool failed);
  void setGripperFault(std::optional<std::string> message);

  /// The installer takes the calibration posts away.
  void removeReferenceTags();

  /// The errors the cell was built with (SimCellOptions::calibration_errors), for tests and
  /// benchmarks; empty for an exactly calibrated cell. describe() gives a log line.
  [[nodiscard]] const std::optional<CalibrationErrors>& calibrationErrors() const;

  [[nodiscard]] GroundTruth groundTruth() const;
  /// A view of the whole table from above (for operators and the sim tool), without noise.
  hw::RgbdFrame renderTopDown(int width_px = 960);
  [[nodiscard]] const Scene& scene() const;

 private:
  struct State;
  class SimArm;
  class SimGripper;
  class SimCamera;
  class SimRfReader;
  explicit SimCell(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// The renderer's primitives for the physics world's current state: everything but the arm's
/// collision spheres (the camera sits among them); the fingers are drawn. Labels follow
/// sim/render's `labels` (objects by their scene index; fingers from labels::kExtraBase).
std::vector<RenderPrimitive> worldPrimitives(const World& world);

/// The RF channel's occluders for the world's current state: each occluder and bin as one shell
/// (its outer box), each cover as one shell around its tiles.
std::vector<RfOccluder> worldRfOccluders(const World& world);

}  // namespace rfgrasp::sim
