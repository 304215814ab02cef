#pragma once
// The UR e-Series arm behind hw::Arm, with no vendor library: RTDE (30004) streams the state at
// the controller's 500 Hz and carries one joint setpoint per cycle back; a URScript control
// program sent over the secondary interface (30002) servos to it (control_program.hpp); the
// dashboard server (29999) powers the arm, releases its brakes and unlocks protective stops.
//
// Threads: one thread receives every RTDE package and answers it with the next setpoint, so the
// setpoints follow the controller's clock. execute() blocks its caller until the motion ends;
// stop() may be called from any thread and takes effect at the next control cycle.
// Faults are data: a protective stop, an emergency stop, a safety violation, a stopped program,
// or a controller that went silent becomes fault() (latched until resetFault()).

#include <memory>
#include <string>

#include "core/geometry/joints.hpp"
#include "core/hw/interfaces.hpp"
#include "drivers/ur/control_program.hpp"

namespace rfgrasp::drivers::ur {

struct UrArmOptions {
  std::string host;
  int rtde_port = 30004;
  int script_port = 30002;
  int dashboard_port = 29999;
  double connect_timeout_s = 5.0;
  double state_timeout_s = 0.1;  ///< no RTDE package for this long: communication fault
  double dashboard_timeout_s = 5.0;
  double reset_timeout_s = 30.0;
  bool power_on_at_start = true;
  double frequency_hz = 500.0;  ///< RTDE output rate, one setpoint per package
  ControlProgramOptions program;
  JointLimits limits;  ///< trajectories are checked against these before anything moves
  /// The trajectory's first point against the arm's state (as the simulated arm checks it).
  double start_tolerance_rad = 1e-3;
  /// A motion has ended when every joint is within this of its goal and at rest.
  double goal_tolerance_rad = 1e-4;
  /// After the trajectory's time, how long the arm may take to settle on its goal.
  double settle_timeout_s = 1.0;
};

/// What the controller last reported, for status pages and benchmarks.
struct UrStatus {
  std::string controller_version;  ///< e.g. "5.11.1.108318"
  double controller_time_s = 0.0;  ///< RTDE `timestamp`
  int robot_mode = -1, safety_mode = 0;
  unsigned safety_status_bits = 0, runtime_state = 0;
  std::array<double, 6> tcp_pose{};  ///< actual_TCP_pose: x y z (m), rotation vector (rad)
  std::uint64_t packages = 0;        ///< RTDE data packages received since connect
};

class UrArm final : public hw::Arm {
 public:
  /// Connects to the controller's three interfaces, checks that it is in remote control,
  /// powers the arm on and releases its brakes (when `power_on_at_start`), and starts the
  /// control program. A connection or protocol failure is an error naming the interface; a
  /// safety stop found at start-up is a fault (the arm is returned; resetFault() clears it).
  static Expected<std::unique_ptr<UrArm>> connect(const UrArmOptions& options);
  ~UrArm() override;
  UrArm(const UrArm&) = delete;
  UrArm& operator=(const UrArm&) = delete;

  Expected<hw::JointState> jointState() override;
  Expected<hw::ExecutionResult> execute(const hw::JointTrajectory& trajectory,
                                        const std::atomic<bool>* cancel) override;
  void stop() override;
  [[nodiscard]] hw::Fault fault() const override;
  /// Reconnects RTDE when it was lost, unlocks a protective stop (waiting out the controller's
  /// 5 s rule), powers on and releases the brakes when needed, and restarts the control program.
  /// Fails, naming the step and the controller's answer, when the cause persists (an e-stop
  /// still pressed) or a step times out.
  Expected<void> resetFault() override;

  [[nodiscard]] UrStatus status() const;

  struct Impl;

 private:
  explicit UrArm(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::drivers::ur
