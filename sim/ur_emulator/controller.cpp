#include "sim/ur_emulator/controller.hpp"

#include <fmt/format.h>

#include <cmath>

namespace rfgrasp::sim {
namespace {

constexpr std::size_t kMaxMessages = 2000;
constexpr std::size_t kMaxScripts = 200;
constexpr double kAtRest_rad_s = 1e-6;

/// TCP pose in the base frame as UR reports it: x, y, z, and a rotation vector.
std::array<double, 6> urPose(const geometry::Pose& T_B_E) {
  const Eigen::AngleAxisd aa(T_B_E.linear());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  const Eigen::Vector3d p = T_B_E.translation();
  return {p.x(), p.y(), p.z(), r.x(), r.y(), r.z()};
}

}  // namespace

Controller::Controller(SimCell& cell, ControllerOptions options)
    : cell_(cell), options_(std::move(options)), remote_control_(options_.remote_control) {
  robot_mode_ = options_.start_powered_off ? UrRobotMode::kPowerOff : UrRobotMode::kRunning;
  stop_deceleration_rad_s2_ = options_.stop_deceleration_rad_s2;
  if (auto js = cell_.arm().jointState()) joint_ = *js;
  command_q_ = joint_.q;
  urscript::addPureBuiltins(builtins_);
  addControllerBuiltins();
  publish();
}

Controller::~Controller() { shutdown(); }

void Controller::addStateListener(StateListener listener) {
  state_listeners_.push_back(std::move(listener));
}
void Controller::addMessageListener(MessageListener listener) {
  message_listeners_.push_back(std::move(listener));
}

void Controller::start() {
  if (running_.exchange(true)) return;
  next_deadline_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { threadMain(); });
}

void Controller::shutdown() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void Controller::threadMain() {
  while (!stop_) {
    std::optional<std::string> script;
    {
      std::lock_guard lock(requests_mutex_);
      if (!pending_scripts_.empty()) {
        script = std::move(pending_scripts_.front());
        pending_scripts_.pop_front();
      }
    }
    if (script) {
      runProgram(*script);
    } else {
      cycle();
    }
  }
}

void Controller::submitScript(std::string text) {
  std::lock_guard lock(requests_mutex_);
  received_scripts_.push_back(text);
  if (received_scripts_.size() > kMaxScripts) received_scripts_.erase(received_scripts_.begin());
  pending_scripts_.push_back(std::move(text));
}

void Controller::request(Request request, std::string reason) {
  std::lock_guard lock(requests_mutex_);
  requests_.emplace_back(request, std::move(reason));
}

void Controller::setRemoteControl(bool remote_control) { remote_control_ = remote_control; }

void Controller::writeInputs(const std::function<void(UrRegisters&)>& write) {
  std::lock_guard lock(requests_mutex_);
  write(inputs_);
}

ControllerStatus Controller::status() const {
  std::lock_guard lock(state_mutex_);
  ControllerStatus s = status_;
  s.remote_control = remote_control_;
  return s;
}

UrControllerState Controller::state() const {
  std::lock_guard lock(state_mutex_);
  return published_;
}

double Controller::time_s() const {
  std::lock_guard lock(state_mutex_);
  return status_.time_s;
}

std::vector<std::string> Controller::receivedScripts() const {
  std::lock_guard lock(requests_mutex_);
  return received_scripts_;
}

std::vector<UrTextMessage> Controller::messages() const {
  std::lock_guard lock(state_mutex_);
  return {messages_.begin(), messages_.end()};
}

void Controller::cycle() {
  applyRequests();
  advanceModes();
  move();
  ++cycles_;
  publish();
  pace();
}

void Controller::applyRequests() {
  std::deque<std::pair<Request, std::string>> requests;
  {
    std::lock_guard lock(requests_mutex_);
    requests.swap(requests_);
    regs_.input_int = inputs_.input_int;
    regs_.input_double = inputs_.input_double;
    regs_.input_bits = inputs_.input_bits;
    if (!pending_scripts_.empty() && program_running_) abort_program_ = true;  // replaced
  }
  for (auto& [req, reason] : requests) {
    switch (req) {
      case Request::kPowerOn:
      case Request::kBrakeRelease:
        if (estop_pressed_) {
          emit(UrMessageLevel::kWarning, "Cannot power on: the emergency stop is pressed");
          break;
        }
        if (robot_mode_ == UrRobotMode::kPowerOff) {
          robot_mode_ = UrRobotMode::kPowerOn;
          mode_timer_s_ = options_.power_on_time_s;
          release_after_power_on_ = req == Request::kBrakeRelease;
        } else if (req == Request::kBrakeRelease && robot_mode_ == UrRobotMode::kPowerOn) {
          release_after_power_on_ = true;
        } else if (req == Request::kBrakeRelease && robot_mode_ == UrRobotMode::kIdle &&
                   !releasing_brakes_) {
          releasing_brakes_ = true;
          mode_timer_s_ = options_.brake_release_time_s;
        }
        break;
      case Request::kPowerOff:
        if (program_running_) abort_program_ = true;
        if (robot_mode_ == UrRobotMode::kRunning) haltArm();
        robot_mode_ = UrRobotMode::kPowerOff;
        releasing_brakes_ = release_after_power_on_ = false;
        break;
      case Request::kUnlockProtectiveStop:
        if (safety_mode_ == UrSafetyMode::kProtectiveStop &&
            cycles_ * kCyclePeriod_s - protective_stop_time_s_ >= kUnlockDelay_s - 1e-9) {
          (void)cell_.arm().resetFault();
          safety_mode_ = UrSafetyMode::kNormal;
          protective_stop_time_s_ = -1.0;
        }
        break;
      case Request::kStopProgram:
        if (program_running_) abort_program_ = true;
        break;
      case Request::kProtectiveStop:
        protectiveStop(reason.empty() ? "injected" : reason, true);
        break;
      case Request::kEmergencyStopPress:
        if (estop_pressed_) break;
        estop_pressed_ = true;
        if (program_running_) abort_program_ = true;
        cell_.emergencyStop("robot emergency stop pressed");
        joint_.qd.setZero();
        safety_mode_ = UrSafetyMode::kRobotEmergencyStop;
        robot_mode_ = UrRobotMode::kPowerOff;
        releasing_brakes_ = release_after_power_on_ = false;
        emit(UrMessageLevel::kError, "Robot emergency stop: the emergency stop button is pressed");
        break;
      case Request::kEmergencyStopRelease:
        if (!estop_pressed_) break;
        estop_pressed_ = false;
        (void)cell_.arm().resetFault();
        safety_mode_ = UrSafetyMode::kNormal;
        protective_stop_time_s_ = -1.0;
        emit(UrMessageLevel::kInfo,
             "Emergency stop released: power on and release the brakes to continue");
        break;
    }
  }
}

void Controller::advanceModes() {
  if (mode_timer_s_ > 0.0) mode_timer_s_ -= kCyclePeriod_s;
  if (mode_timer_s_ > 1e-9) return;
  if (robot_mode_ == UrRobotMode::kPowerOn) {
    robot_mode_ = UrRobotMode::kIdle;
    if (release_after_power_on_) {
      release_after_power_on_ = false;
      releasing_brakes_ = true;
      mode_timer_s_ = options_.brake_release_time_s;
    }
  } else if (robot_mode_ == UrRobotMode::kIdle && releasing_brakes_) {
    releasing_brakes_ = false;
    robot_mode_ = UrRobotMode::kRunning;
    if (auto js = cell_.arm().jointState()) joint_ = *js;
    command_q_ = joint_.q;
  }
}

void Controller::move() {
  const double dt = kCyclePeriod_s;
  const bool can_move =
      robot_mode_ == UrRobotMode::kRunning && safety_mode_ == UrSafetyMode::kNormal;
  const bool moving = joint_.qd.cwiseAbs().maxCoeff() > kAtRest_rad_s;
  if (!can_move || (motion_ == Motion::kNone && !moving)) {
    if (!can_move) joint_.qd.setZero();
    command_q_ = joint_.q;
    command_qd_.setZero();
    return;
  }
  JointVector target;
  if (motion_ == Motion::kServo) {
    target = command_q_ + (servo_target_ - command_q_) * servo_gain_per_cycle_;
  } else {
    // Decelerate every joint toward rest (stopj, or a motion left without a command).
    const double a =
        motion_ == Motion::kStop ? stop_deceleration_rad_s2_ : options_.stop_deceleration_rad_s2;
    JointVector v = joint_.qd;
    for (int j = 0; j < kArmDof; ++j) {
      const double dv = std::min(std::abs(v[j]), a * dt);
      v[j] -= std::copysign(dv, v[j]);
    }
    target = joint_.q + v * dt;
  }
  command_qd_ = (target - command_q_) / dt;
  command_q_ = target;
  auto js = cell_.servoArm(target, dt);
  const hw::Fault fault = cell_.arm().fault();
  if (js) joint_ = *js;
  if (fault.kind == hw::FaultKind::kProtectiveStop) {
    joint_.qd.setZero();
    protectiveStop(fault.message, false);
  } else if (!js) {
    // The controller's safety system stops the arm at a joint limit (a protective stop).
    protectiveStop(js.error().message, true);
  }
}

void Controller::protectiveStop(const std::string& reason, bool halt_arm) {
  if (safety_mode_ != UrSafetyMode::kNormal) return;
  if (halt_arm) {
    cell_.emergencyStop("protective stop: " + reason);  // the arm stops at once, and stays
    joint_.qd.setZero();
  }
  safety_mode_ = UrSafetyMode::kProtectiveStop;
  protective_stop_time_s_ = cycles_ * kCyclePeriod_s;
  if (program_running_) abort_program_ = true;
  std::string_view why = reason;
  if (why.starts_with("protective stop: ")) why.remove_prefix(17);  // the cell's own wording
  emit(UrMessageLevel::kError, fmt::format("Protective stop: {}", why));
}

void Controller::haltArm() {
  if (!cell_.arm().fault().active()) {
    cell_.emergencyStop("brakes engaged");
    (void)cell_.arm().resetFault();
  }
  joint_.qd.setZero();
}

void Controller::publish() {
  UrControllerState s;
  s.timestamp_s = cycles_ * kCyclePeriod_s;
  s.target_q = command_q_;
  s.target_qd = command_qd_;
  s.actual_q = joint_.q;
  s.actual_qd = joint_.qd;
  const robot::RobotModel& model = cell_.robot();
  const geometry::Pose T_B_W = model.basePose().inverse();
  s.actual_tcp_pose = urPose(T_B_W * model.tcpPose(joint_.q));
  s.target_tcp_pose = urPose(T_B_W * model.tcpPose(command_q_));
  s.robot_mode = robot_mode_;
  s.safety_mode = safety_mode_;
  s.runtime_state = runtime_state_;
  const bool powered = robot_mode_ == UrRobotMode::kPowerOn || robot_mode_ == UrRobotMode::kIdle ||
                       robot_mode_ == UrRobotMode::kRunning;
  s.robot_status_bits =
      (powered ? robot_bits::kPowerOn : 0u) | (program_running_ ? robot_bits::kProgramRunning : 0u);
  std::int32_t jm = joint_modes::kPowerOff;
  if (robot_mode_ == UrRobotMode::kPowerOn) jm = joint_modes::kBooting;
  if (robot_mode_ == UrRobotMode::kIdle) jm = joint_modes::kIdle;
  if (robot_mode_ == UrRobotMode::kRunning) jm = joint_modes::kRunning;
  s.joint_mode.fill(jm);
  const bool can_move =
      robot_mode_ == UrRobotMode::kRunning && safety_mode_ == UrSafetyMode::kNormal;
  s.speed_scaling = can_move ? 1.0 : 0.0;
  s.registers = regs_;
  {
    std::lock_guard lock(state_mutex_);
    published_ = s;
    status_.time_s = s.timestamp_s;
    status_.robot_mode = robot_mode_;
    status_.safety_mode = safety_mode_;
    status_.runtime_state = runtime_state_;
    status_.program_name = program_name_;
    status_.emergency_stop_pressed = estop_pressed_;
    status_.protective_stop_time_s = protective_stop_time_s_;
    status_.last_error = last_error_;
  }
  for (const auto& listener : state_listeners_) listener(s);
}

void Controller::pace() {
  using namespace std::chrono;
  const auto period =
      duration_cast<steady_clock::duration>(duration<double>(kCyclePeriod_s / options_.time_scale));
  next_deadline_ += period;
  const auto now = steady_clock::now();
  // Behind by more than a few cycles (a slow host): controller time slows rather than bursts.
  if (now > next_deadline_ + 10 * period) next_deadline_ = now;
  std::this_thread::sleep_until(next_deadline_);
}

void Controller::emit(UrMessageLevel level, std::string text, int script_line, bool to_rtde) {
  UrTextMessage m;
  m.text = std::move(text);
  m.source = "Controller";
  m.level = level;
  m.time_s = cycles_ * kCyclePeriod_s;
  m.script_line = script_line;
  m.to_rtde = to_rtde;
  {
    std::lock_guard lock(state_mutex_);
    messages_.push_back(m);
    if (messages_.size() > kMaxMessages) messages_.pop_front();
  }
  for (const auto& listener : message_listeners_) listener(m);
}

}  // namespace rfgrasp::sim
