#pragma once
// The rfgrasp-sim subcommands. main.cpp parses the command line into these structs; each
// run* function returns the process exit code (0 ok, 1 failure, 2 bad input) and prints its
// errors to stderr.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace rfgrasp::tools {

struct RenderArgs {
  std::string scenario_path;
  std::string out_dir;
  std::uint64_t seed = 1;
  std::string robot_urdf;  ///< URDF for the camera pose from the scenario's initial_q
  std::optional<std::array<double, 6>> camera_xyz_rpy;  ///< overrides the robot
  bool noise = true;
  bool lighting_variation = true;
  bool shadows = true;
  int topdown_width_px = 960;
};
int runRender(const RenderArgs& args);

struct GenerateArgs {
  std::string kind = "occlusion";  ///< occlusion | cover | two-boxes | sort
  int m = 1;
  int n = 0;  ///< 0: the kind's default (the paper's N for M)
  std::uint64_t seed = 1;
  bool full_occlusion = false;
  bool target_anywhere = false;
  std::string robot_urdf;
  std::string out_path;  ///< empty: stdout
};
int runGenerate(const GenerateArgs& args);

/// The protocol emulators of a simulated cell: the UR controller (RTDE, primary/secondary,
/// dashboard) and the Robotiq gripper (Modbus TCP and RTU on a pseudo-terminal).
struct ServeArgs {
  std::string scenario_path;
  std::string robot_urdf;
  std::uint64_t seed = 1;
  std::string host = "127.0.0.1";
  int rtde_port = 30004, primary_port = 30001, secondary_port = 30002, dashboard_port = 29999;
  int modbus_port = 5020;  ///< Modbus TCP (502 needs root)
  double time_scale = 1.0;
  bool powered_off = false;  ///< start as a controller just booted: power on, brake release
};
int runServe(const ServeArgs& args);

}  // namespace rfgrasp::tools
