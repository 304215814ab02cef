#pragma once
// The values a UR e-Series controller reports, with the numbers UR's client interface, RTDE
// guide and dashboard server documentation give them, and the per-cycle state the emulated
// controller publishes. Plain data, no transport.

#include <array>
#include <bitset>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/geometry/joints.hpp"

namespace rfgrasp::sim {

/// UR robot modes (RTDE `robot_mode`, dashboard `robotmode`).
enum class UrRobotMode : std::int32_t {
  kNoController = -1,
  kDisconnected = 0,
  kConfirmSafety = 1,
  kBooting = 2,
  kPowerOff = 3,
  kPowerOn = 4,
  kIdle = 5,  ///< powered, brakes engaged
  kBackdrive = 6,
  kRunning = 7,  ///< powered, brakes released: programs may move the arm
};

/// UR safety modes (RTDE `safety_mode`, dashboard `safetymode` / `safetystatus`).
enum class UrSafetyMode : std::int32_t {
  kNormal = 1,
  kReduced = 2,
  kProtectiveStop = 3,
  kRecovery = 4,
  kSafeguardStop = 5,
  kSystemEmergencyStop = 6,
  kRobotEmergencyStop = 7,
  kViolation = 8,
  kFault = 9,
};

/// UR program runtime states (RTDE `runtime_state`).
enum class UrRuntimeState : std::uint32_t {
  kStopping = 0,
  kStopped = 1,
  kPlaying = 2,
  kPausing = 3,
  kPaused = 4,
  kResuming = 5,
};

/// Bits of RTDE `safety_status_bits`.
namespace safety_bits {
inline constexpr std::uint32_t kNormal = 1u << 0;
inline constexpr std::uint32_t kReduced = 1u << 1;
inline constexpr std::uint32_t kProtectiveStopped = 1u << 2;
inline constexpr std::uint32_t kRecovery = 1u << 3;
inline constexpr std::uint32_t kSafeguardStopped = 1u << 4;
inline constexpr std::uint32_t kSystemEmergencyStopped = 1u << 5;
inline constexpr std::uint32_t kRobotEmergencyStopped = 1u << 6;
inline constexpr std::uint32_t kEmergencyStopped = 1u << 7;
inline constexpr std::uint32_t kViolation = 1u << 8;
inline constexpr std::uint32_t kFault = 1u << 9;
inline constexpr std::uint32_t kStoppedDueToSafety = 1u << 10;
}  // namespace safety_bits

/// Bits of RTDE `robot_status_bits`.
namespace robot_bits {
inline constexpr std::uint32_t kPowerOn = 1u << 0;
inline constexpr std::uint32_t kProgramRunning = 1u << 1;
inline constexpr std::uint32_t kTeachButtonPressed = 1u << 2;
inline constexpr std::uint32_t kPowerButtonPressed = 1u << 3;
}  // namespace robot_bits

/// UR joint modes (RTDE `joint_mode`), those the emulator reports.
namespace joint_modes {
inline constexpr std::int32_t kBackdrive = 238;
inline constexpr std::int32_t kPowerOff = 239;
inline constexpr std::int32_t kBooting = 247;
inline constexpr std::int32_t kRunning = 253;
inline constexpr std::int32_t kIdle = 255;
}  // namespace joint_modes

/// The name the dashboard server prints for a mode ("RUNNING", "PROTECTIVE_STOP", ...).
std::string_view toString(UrRobotMode mode);
std::string_view toString(UrSafetyMode mode);
/// "STOPPED", "PLAYING", "PAUSED" as the dashboard's programState prints them.
std::string_view toString(UrRuntimeState state);

/// The safety_status_bits word that goes with a safety mode.
std::uint32_t safetyStatusBits(UrSafetyMode mode);

/// Severity of a controller text message (RTDE TEXT_MESSAGE warning level).
enum class UrMessageLevel : std::uint8_t { kException = 0, kError = 1, kWarning = 2, kInfo = 3 };

/// A message the controller emits (program errors, safety events, textmsg output).
struct UrTextMessage {
  std::string text;
  std::string source;
  UrMessageLevel level = UrMessageLevel::kInfo;
  double time_s = 0.0;  ///< controller time
  /// Program errors: the script line (primary interface runtime exception messages carry it).
  int script_line = -1;
  /// False for what the real controller logs but does not put on RTDE (textmsg output).
  bool to_rtde = true;
};

/// The general purpose registers RTDE and URScript share (48 of each, 128 bits).
struct UrRegisters {
  static constexpr int kCount = 48;
  static constexpr int kBitCount = 128;
  std::array<std::int32_t, kCount> input_int{};
  std::array<double, kCount> input_double{};
  std::bitset<kBitCount> input_bits;
  std::array<std::int32_t, kCount> output_int{};
  std::array<double, kCount> output_double{};
  std::bitset<kBitCount> output_bits;
};

/// Everything one control cycle publishes (the RTDE outputs are read from this).
struct UrControllerState {
  double timestamp_s = 0.0;  ///< controller time since boot
  JointVector target_q = JointVector::Zero();
  JointVector target_qd = JointVector::Zero();
  JointVector actual_q = JointVector::Zero();
  JointVector actual_qd = JointVector::Zero();
  /// TCP in the base frame: x, y, z (m), rotation vector rx, ry, rz (rad).
  std::array<double, 6> actual_tcp_pose{};
  std::array<double, 6> target_tcp_pose{};
  UrRobotMode robot_mode = UrRobotMode::kPowerOff;
  UrSafetyMode safety_mode = UrSafetyMode::kNormal;
  UrRuntimeState runtime_state = UrRuntimeState::kStopped;
  std::uint32_t robot_status_bits = 0;
  std::array<std::int32_t, 6> joint_mode{};
  double speed_scaling = 1.0;
  double target_speed_fraction = 1.0;
  UrRegisters registers;
};

/// The controller software version reported over RTDE, the primary interface and the dashboard.
struct UrVersion {
  std::uint32_t major = 5, minor = 12, bugfix = 6, build = 1102099;
};

}  // namespace rfgrasp::sim
