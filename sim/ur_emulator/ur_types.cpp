#include "sim/ur_emulator/ur_types.hpp"

namespace rfgrasp::sim {

std::string_view toString(UrRobotMode mode) {
  switch (mode) {
    case UrRobotMode::kNoController:
      return "NO_CONTROLLER";
    case UrRobotMode::kDisconnected:
      return "DISCONNECTED";
    case UrRobotMode::kConfirmSafety:
      return "CONFIRM_SAFETY";
    case UrRobotMode::kBooting:
      return "BOOTING";
    case UrRobotMode::kPowerOff:
      return "POWER_OFF";
    case UrRobotMode::kPowerOn:
      return "POWER_ON";
    case UrRobotMode::kIdle:
      return "IDLE";
    case UrRobotMode::kBackdrive:
      return "BACKDRIVE";
    case UrRobotMode::kRunning:
      return "RUNNING";
  }
  return "UNKNOWN";
}

std::string_view toString(UrSafetyMode mode) {
  switch (mode) {
    case UrSafetyMode::kNormal:
      return "NORMAL";
    case UrSafetyMode::kReduced:
      return "REDUCED";
    case UrSafetyMode::kProtectiveStop:
      return "PROTECTIVE_STOP";
    case UrSafetyMode::kRecovery:
      return "RECOVERY";
    case UrSafetyMode::kSafeguardStop:
      return "SAFEGUARD_STOP";
    case UrSafetyMode::kSystemEmergencyStop:
      return "SYSTEM_EMERGENCY_STOP";
    case UrSafetyMode::kRobotEmergencyStop:
      return "ROBOT_EMERGENCY_STOP";
    case UrSafetyMode::kViolation:
      return "VIOLATION";
    case UrSafetyMode::kFault:
      return "FAULT";
  }
  return "UNKNOWN";
}

std::string_view toString(UrRuntimeState state) {
  switch (state) {
    case UrRuntimeState::kPlaying:
    case UrRuntimeState::kResuming:
      return "PLAYING";
    case UrRuntimeState::kPaused:
    case UrRuntimeState::kPausing:
      return "PAUSED";
    case UrRuntimeState::kStopping:
    case UrRuntimeState::kStopped:
      return "STOPPED";
  }
  return "STOPPED";
}

std::uint32_t safetyStatusBits(UrSafetyMode mode) {
  using namespace safety_bits;
  switch (mode) {
    case UrSafetyMode::kNormal:
      return kNormal;
    case UrSafetyMode::kReduced:
      return kReduced;
    case UrSafetyMode::kProtectiveStop:
      return kProtectiveStopped | kStoppedDueToSafety;
    case UrSafetyMode::kRecovery:
      return kRecovery;
    case UrSafetyMode::kSafeguardStop:
      return kSafeguardStopped | kStoppedDueToSafety;
    case UrSafetyMode::kSystemEmergencyStop:
      return kSystemEmergencyStopped | kEmergencyStopped | kStoppedDueToSafety;
    case UrSafetyMode::kRobotEmergencyStop:
      return kRobotEmergencyStopped | kEmergencyStopped | kStoppedDueToSafety;
    case UrSafetyMode::kViolation:
      return kViolation | kStoppedDueToSafety;
    case UrSafetyMode::kFault:
      return kFault | kStoppedDueToSafety;
  }
  return 0;
}

}  // namespace rfgrasp::sim
