#pragma once
// The real devices of a cell (`cell.hardware: real`): which driver serves the arm and the
// gripper and how to reach them, and the in-process emulators that stand in for them where no
// robot is attached. Plain settings; the drivers live in drivers/, the composition in daemon/.

#include <optional>
#include <string>

#include "core/config/yaml_reader.hpp"

namespace rfgrasp::config {

/// A UR e-Series controller (driver `ur_rtde`): RTDE for state and setpoints, the secondary
/// interface for the control program, the dashboard server for power and safety.
struct UrArmConfig {
  std::string host;
  int rtde_port = 30004;
  int script_port = 30002;  ///< secondary interface: URScript sent here runs as the program
  int dashboard_port = 29999;
  double connect_timeout_s = 5.0;
  /// No RTDE data package for this long is a communication fault (the controller sends 500/s).
  double state_timeout_s = 0.1;
  /// servoj's smoothing: lookahead time in [0.03, 0.2] s and gain in [100, 2000].
  double servo_lookahead_s = 0.1;
  double servo_gain = 300.0;
  /// The program's stopj on cancel and on a lost heartbeat, rad/s^2.
  double stop_deceleration_rad_s2 = 3.0;
  /// Control cycles without a new heartbeat after which the program stops the arm on its own.
  int watchdog_cycles = 50;
  double dashboard_timeout_s = 5.0;
  /// How long a reset may wait for the controller (unlocking a protective stop is refused for
  /// 5 s after it; powering on and releasing the brakes take seconds).
  double reset_timeout_s = 30.0;
  /// At start-up, power the arm on and release its brakes when it is off.
  bool power_on_at_start = true;
};

/// A Robotiq 2F-85 over Modbus (driver `robotiq_2f85`): RTU on a serial line or TCP.
struct RobotiqGripperConfig {
  struct Rtu {
    std::string device;  ///< e.g. a USB RS-485 adapter's tty
    int baud = 115200;   ///< 8N1, as the gripper ships
  };
  struct Tcp {
    std::string host;
    int port = 502;
  };
  std::optional<Rtu> rtu;  ///< exactly one of rtu and tcp
  std::optional<Tcp> tcp;
  int unit_id = 9;
  double response_timeout_s = 0.5;
  double activation_timeout_s = 10.0;
  double motion_timeout_s = 5.0;
};

/// The RealSense D415 through the ROS 2 camera node's topics (driver `realsense_ros`, in the
/// `camera:` section as `driver:` and `ros:`).
struct RosCameraConfig {
  int domain_id = 0;            ///< the camera node's ROS_DOMAIN_ID
  bool localhost_only = false;  ///< the node runs on this host (UDP on the loopback only)
  std::string color_topic = "/camera/camera/color/image_raw";
  std::string depth_topic = "/camera/camera/aligned_depth_to_color/image_raw";
  std::string info_topic = "/camera/camera/color/camera_info";
  double pair_tolerance_s = 0.02;  ///< colour and depth stamps this close make a frame
};

/// An RFID reader over LLRP with Impinj's phase reports (driver `llrp`, in the `rf:` section as
/// `reader:`); the antennas' poses are the `rf.antennas` of the cell config.
struct LlrpReaderConfig {
  std::string host;
  int port = 5084;
  double transmit_power_dbm = 30.0;
  double keepalive_period_s = 1.0;
  double connect_timeout_s = 3.0;
};

/// The devices' protocol emulators of the simulated cell, run inside the daemon: the real drivers
/// reach them over loopback (TCP, a pseudo-terminal, DDS).
/// For trying the drivers and the daemon without a robot; never on a real cell.
struct EmulatorConfig {
  /// Controller time runs this many times faster than the wall clock.
  double time_scale = 1.0;
  /// The gripper's link to its emulator: "tcp" or "rtu" (a pseudo-terminal).
  std::string gripper_link = "tcp";
};

struct DeviceConfig {
  std::optional<UrArmConfig> arm;               ///< `arm:`, driver ur_rtde
  std::optional<RobotiqGripperConfig> gripper;  ///< `gripper:`, driver robotiq_2f85
  std::optional<RosCameraConfig> camera;        ///< `camera: {driver: realsense_ros, ros:}`
  std::optional<LlrpReaderConfig> reader;       ///< `rf: {reader: {driver: llrp, host}}`
  std::optional<EmulatorConfig> emulator;       ///< `emulator:`
};

/// Reads `arm:`, `gripper:` and `emulator:` from the config's root. With `real` hardware the arm
/// and the gripper are required (the error names the missing section); an emulator needs real
/// hardware and loopback hosts.
DeviceConfig readDeviceConfig(MapReader& root, bool real_hardware);

/// Reads `reader:` of the `rf:` section (required with real hardware).
std::optional<LlrpReaderConfig> readRfReader(MapReader& rf, bool real_hardware);

/// Reads `driver:` and `ros:` of the `camera:` section (the rest is the cell config's).
std::optional<RosCameraConfig> readCameraDriver(MapReader& camera, bool real_hardware);

}  // namespace rfgrasp::config
