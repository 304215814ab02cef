#pragma once
// The emulated controller: robot and safety state machine, the 2 ms control loop that servos
// the simulated arm, and the URScript program it runs. One thread runs the loop and the
// program (the program's time-consuming calls are where cycles run); the protocol servers talk
// to it only through the thread-safe calls below, so nothing in the loop waits on a socket.

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sim/drivers/sim_cell.hpp"
#include "sim/ur_emulator/ur_types.hpp"
#include "sim/ur_emulator/urscript_builtins.hpp"
#include "sim/ur_emulator/urscript_interpreter.hpp"

namespace rfgrasp::sim {

struct ControllerOptions {
  /// Controller seconds per wall-clock second (tests run faster, e.g. 4 to 10). Everything
  /// timed follows controller time; when the host cannot keep up, controller time slows
  /// instead of skipping cycles.
  double time_scale = 1.0;
  /// Start in POWER_OFF (needs power on and brake release) instead of RUNNING.
  bool start_powered_off = false;
  /// Scripts and the dashboard's action commands are refused in local control.
  bool remote_control = true;
  double power_on_time_s = 0.5;       ///< POWER_ON (booting) before IDLE
  double brake_release_time_s = 0.5;  ///< IDLE before RUNNING after "brake release"
  /// How a motion without a new command (program stopped, sync() after servoj) comes to rest.
  double stop_deceleration_rad_s2 = 4.0;
  urscript::InterpreterOptions interpreter;
  UrVersion version;
};

/// What the dashboard and tests ask about (a consistent copy).
struct ControllerStatus {
  double time_s = 0.0;
  UrRobotMode robot_mode = UrRobotMode::kPowerOff;
  UrSafetyMode safety_mode = UrSafetyMode::kNormal;
  UrRuntimeState runtime_state = UrRuntimeState::kStopped;
  std::string program_name = "<unnamed>";  ///< the last program started
  bool remote_control = true;
  bool emergency_stop_pressed = false;
  double protective_stop_time_s = -1.0;   ///< when the current protective stop began
  std::optional<std::string> last_error;  ///< the last compile, runtime or refusal message
};

class Controller {
 public:
  static constexpr double kCyclePeriod_s = 0.002;  ///< e-Series: 500 Hz
  /// A protective stop cannot be unlocked sooner than this after it began.
  static constexpr double kUnlockDelay_s = 5.0;

  /// Requests applied at the start of the next cycle.
  enum class Request {
    kPowerOn,
    kPowerOff,
    kBrakeRelease,
    kUnlockProtectiveStop,
    kStopProgram,
    kProtectiveStop,
    kEmergencyStopPress,
    kEmergencyStopRelease,
  };

  /// `cell` must outlive the controller. Call start() to run the loop.
  Controller(SimCell& cell, ControllerOptions options);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  using StateListener = std::function<void(const UrControllerState&)>;
  using MessageListener = std::function<void(const UrTextMessage&)>;
  /// Called on the control thread after every cycle (must not block). Add before start().
  void addStateListener(StateListener listener);
  /// Called on the control thread for every message the controller emits. Add before start().
  void addMessageListener(MessageListener listener);

  void start();
  /// Stops the program and the loop; idempotent.
  void shutdown();

  /// Queues a script to compile and run, replacing the running program (thread-safe).
  void submitScript(std::string text);
  /// Queues a request (thread-safe); `reason` is for kProtectiveStop.
  void request(Request request, std::string reason = {});
  void setRemoteControl(bool remote_control);
  /// Applies an RTDE input package to the input registers; the program sees it from the next
  /// cycle on (thread-safe).
  void writeInputs(const std::function<void(UrRegisters&)>& write);

  [[nodiscard]] ControllerStatus status() const;
  /// The state the last cycle published.
  [[nodiscard]] UrControllerState state() const;
  [[nodiscard]] double time_s() const;
  [[nodiscard]] std::vector<std::string> receivedScripts() const;
  [[nodiscard]] std::vector<UrTextMessage> messages() const;
  /// The options it was built with (immutable, so any thread may read them).
  [[nodiscard]] const ControllerOptions& options() const { return options_; }

 private:
  enum class Motion { kNone, kServo, kStop };

  void threadMain();
  /// One control cycle: requests, mode timers, motion, publication, pacing.
  void cycle();
  /// Runs `count` cycles for the program; kAborted once the program must stop.
  urscript::ScriptExpected<void> programCycles(int count, int line);
  void runProgram(const std::string& text);
  void addControllerBuiltins();
  void applyRequests();
  void advanceModes();
  void move();
  void publish();
  void pace();
  void protectiveStop(const std::string& reason, bool halt_arm);
  /// Stops the arm where it is (brakes), without leaving it in fault.
  void haltArm();
  void emit(UrMessageLevel level, std::string text, int script_line = -1, bool to_rtde = true);
  [[nodiscard]] std::optional<std::string> refusal() const;

  SimCell& cell_;
  const ControllerOptions options_;
  std::vector<StateListener> state_listeners_;
  std::vector<MessageListener> message_listeners_;
  urscript::BuiltinTable builtins_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};

  // Written by other threads, read by the control thread.
  mutable std::mutex requests_mutex_;
  std::deque<std::pair<Request, std::string>> requests_;
  std::deque<std::string> pending_scripts_;  // run in order; each replaces the one before
  std::vector<std::string> received_scripts_;
  UrRegisters inputs_;  // only the input_* parts are used
  std::atomic<bool> remote_control_;

  // Published by the control thread.
  mutable std::mutex state_mutex_;
  UrControllerState published_;
  ControllerStatus status_;
  std::deque<UrTextMessage> messages_;

  // Control-thread state.
  std::int64_t cycles_ = 0;
  std::chrono::steady_clock::time_point next_deadline_;
  UrRobotMode robot_mode_ = UrRobotMode::kRunning;
  UrSafetyMode safety_mode_ = UrSafetyMode::kNormal;
  UrRuntimeState runtime_state_ = UrRuntimeState::kStopped;
  bool estop_pressed_ = false;
  bool release_after_power_on_ = false;
  double mode_timer_s_ = 0.0;  // time left in POWER_ON, or in IDLE while releasing brakes
  bool releasing_brakes_ = false;
  double protective_stop_time_s_ = -1.0;
  bool program_running_ = false;
  bool abort_program_ = false;
  std::string program_name_ = "<unnamed>";
  std::optional<std::string> last_error_;
  UrRegisters regs_;
  hw::JointState joint_;
  JointVector command_q_ = JointVector::Zero();   // the servo setpoint (target_q)
  JointVector command_qd_ = JointVector::Zero();  // its rate (target_qd)
  Motion motion_ = Motion::kNone;
  JointVector servo_target_ = JointVector::Zero();
  double servo_gain_per_cycle_ = 1.0;  // fraction of the error the setpoint closes per cycle
  double stop_deceleration_rad_s2_ = 4.0;
};

}  // namespace rfgrasp::sim
