#pragma once
// The real devices of a cell (drivers/), from its config; with `emulator:`, the same drivers
// against protocol emulators of the simulated cell, served on loopback (the camera node's
// topics under a namespace of this process's, so that daemons on one host do not mix them).

#include <memory>

#include "core/config/cell_config.hpp"
#include "core/robot/robot_model.hpp"
#include "drivers/llrp/llrp_reader.hpp"
#include "drivers/robotiq/gripper.hpp"
#include "drivers/ros_camera/ros_camera.hpp"
#include "drivers/ur/ur_arm.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/llrp_emulator/llrp_emulator.hpp"
#include "sim/robotiq_emulator/robotiq_emulator.hpp"
#include "sim/ros_camera_emulator/ros_camera_emulator.hpp"
#include "sim/ur_emulator/ur_emulator.hpp"

namespace rfgrasp::daemon {

struct Devices {
  // Declared before the drivers, so that the drivers close their links first.
  std::unique_ptr<sim::UrEmulator> arm_emulator;
  std::unique_ptr<sim::RobotiqEmulator> gripper_emulator;
  std::unique_ptr<sim::RosCameraEmulator> camera_emulator;
  std::unique_ptr<sim::LlrpEmulator> reader_emulator;
  std::unique_ptr<drivers::ur::UrArm> arm;
  std::unique_ptr<drivers::robotiq::Robotiq2F85> gripper;
  std::unique_ptr<drivers::ros_camera::RosCamera> camera;
  std::unique_ptr<drivers::llrp::LlrpReader> reader;
};

/// The driver options a config asks for.
drivers::ur::UrArmOptions urArmOptions(const config::UrArmConfig& c, const JointLimits& limits);
drivers::robotiq::Robotiq2F85Options robotiqOptions(const config::RobotiqGripperConfig& c);
drivers::llrp::LlrpReaderOptions llrpOptions(const config::LlrpReaderConfig& c,
                                             const config::RfConfig& rf);
drivers::ros_camera::RosCameraOptions rosCameraOptions(const config::RosCameraConfig& c,
                                                       const config::CameraConfig& camera);

/// Connects the arm and gripper drivers of `cfg` (cell.hardware: real). With cfg's emulator
/// section, first starts the emulators over `emulated` and points the drivers at them.
/// Errors name the device and what failed.
Expected<Devices> connectDevices(const config::CellConfig& cfg, const robot::RobotModel& robot,
                                 sim::SimCell* emulated);

/// Whether the arm can move now (no fault); else kUnavailable naming its fault.
Expected<void> armReady(const hw::Arm& arm);

/// Whether every device can serve a task now: the arm without a fault (powered, running the
/// control program, in remote control), the gripper answering and activated, the reader
/// connected with every antenna, the camera's frames arriving within `camera_stale_s`. Else
/// kUnavailable naming the first device that is not, what it reported and what to do.
Expected<void> devicesReady(Devices& devices, double camera_stale_s);

}  // namespace rfgrasp::daemon
