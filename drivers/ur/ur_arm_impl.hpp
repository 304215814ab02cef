#pragma once
// UrArm's inside, shared by its two files: ur_arm.cpp (the RTDE stream and motions) and
// ur_arm_bringup.cpp (connecting, the dashboard steps, the control program).

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "drivers/ur/dashboard_client.hpp"
#include "drivers/ur/rtde_client.hpp"
#include "drivers/ur/ur_arm.hpp"

namespace rfgrasp::drivers::ur {

// UR's robot_mode, safety_mode and runtime_state values (RTDE guide, client interface docs).
namespace robot_mode {
inline constexpr int kPowerOff = 3, kIdle = 5, kRunning = 7;
}
namespace safety_mode {
inline constexpr int kNormal = 1, kReduced = 2, kProtectiveStop = 3, kRecovery = 4,
                     kSafeguardStop = 5, kSystemEmergencyStop = 6, kRobotEmergencyStop = 7,
                     kViolation = 8, kFault = 9, kAutomaticModeSafeguardStop = 12,
                     kThreePositionEnablingStop = 13;
}
namespace runtime_state {
inline constexpr unsigned kPlaying = 2;
}
const char* robotModeName(int mode);
const char* safetyModeName(int mode);

/// One trajectory in progress, advanced by the stream thread.
struct Motion {
  hw::JointTrajectory trajectory;
  const std::atomic<bool>* cancel = nullptr;
  double duration_s = 0.0;
  std::optional<double> t0_s;  ///< controller time of its first setpoint
  bool stopping = false;
  int stop_cycles = 0;
  bool done = false;
  hw::ExecutionResult result;
};

struct UrArm::Impl {
  UrArmOptions options;
  std::string version;

  // Connections. `rtde` is replaced only by a reset, with the stream thread joined.
  std::unique_ptr<RtdeClient> rtde;
  std::unique_ptr<DashboardClient> dashboard;
  rtde::Recipe outputs, inputs;
  std::thread stream;
  std::atomic<bool> quit{false};
  std::atomic<bool> stop_requested{false};
  std::mutex reset_mutex;  ///< one reset at a time

  // What the controller reports and the driver's view of it, under `mutex`.
  mutable std::mutex mutex;
  std::condition_variable changed;
  bool connected = false;
  bool have_state = false;
  hw::JointState state;
  UrStatus status;
  std::int32_t echo = 0;
  std::int32_t beat = 0;
  bool program_expected = false;  ///< the program runs and answers: its stopping is a fault
  hw::Fault fault;                ///< latched
  std::string last_message;       ///< the controller's last error or warning text
  std::optional<Motion> motion;

  // ur_arm.cpp
  Expected<void> openRtde();
  void runStream();
  void onPackage(const std::vector<rtde::Value>& values);
  hw::Fault faultFromState() const;
  void latch(hw::Fault f);
  void finishMotion(hw::ExecutionResult::Status status);
  void onText(const rtde::TextMessage& m);
  void stopStream();

  // ur_arm_bringup.cpp
  Expected<std::string> dash(const std::string& command);
  Expected<void> waitRobotMode(int mode, std::chrono::steady_clock::time_point deadline);
  Expected<void> clearSafetyStop(std::chrono::steady_clock::time_point deadline);
  Expected<void> powerUp(std::chrono::steady_clock::time_point deadline);
  Expected<void> startProgram(std::chrono::steady_clock::time_point deadline);
};

}  // namespace rfgrasp::drivers::ur
