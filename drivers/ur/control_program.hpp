#pragma once
// The URScript program the driver runs on the controller, and the RTDE registers it shares with
// the driver. The driver streams one joint setpoint per control cycle; the program servos to it
// (servoj), stops with a controlled deceleration (stopj) when asked, and stops on its own when
// the driver's heartbeat stops changing, so that a crashed or disconnected daemon never leaves
// the arm moving.
//
// Registers (the upper half, 24..47, which fieldbus adapters leave to RTDE clients):
//   input_int_register_24     heartbeat: the driver counts it up with every package it sends
//   input_int_register_25     mode: 0 hold, 1 servo to the setpoint, 2 stop (stopj)
//   input_double_register_24..29   the joint setpoint, rad
//   output_int_register_24    the heartbeat the program last acted on; -1 after its watchdog
//                             stopped the arm

#include <cstdint>
#include <string>

namespace rfgrasp::drivers::ur {

inline constexpr int kHeartbeatRegister = 24;
inline constexpr int kModeRegister = 25;
inline constexpr int kSetpointRegister = 24;  ///< first of six double registers
inline constexpr int kEchoRegister = 24;
inline constexpr std::int32_t kWatchdogTripped = -1;

enum class ServoMode : std::int32_t { kHold = 0, kServo = 1, kStop = 2 };

struct ControlProgramOptions {
  double period_s = 0.002;  ///< the controller's cycle (e-Series: 500 Hz)
  double lookahead_s = 0.1;
  double gain = 300.0;
  double stop_deceleration_rad_s2 = 3.0;
  int watchdog_cycles = 50;
};

/// The program's name as the dashboard's "programState" reports it.
inline constexpr const char* kControlProgramName = "rfgrasp_control";

/// The program's URScript text.
std::string controlProgram(const ControlProgramOptions& options);

}  // namespace rfgrasp::drivers::ur
