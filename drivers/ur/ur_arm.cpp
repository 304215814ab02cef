#include "drivers/ur/ur_arm.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "core/hw/trajectory.hpp"
#include "drivers/ur/ur_arm_impl.hpp"

namespace rfgrasp::drivers::ur {

namespace {

const std::vector<std::string> kOutputs = {
    "timestamp",          "actual_q",      "actual_qd",
    "actual_TCP_pose",    "robot_mode",    "safety_mode",
    "safety_status_bits", "runtime_state", fmt::format("output_int_register_{}", kEchoRegister)};

std::vector<std::string> inputNames() {
  std::vector<std::string> n = {fmt::format("input_int_register_{}", kHeartbeatRegister),
                                fmt::format("input_int_register_{}", kModeRegister)};
  for (int j = 0; j < kArmDof; ++j) {
    n.push_back(fmt::format("input_double_register_{}", kSetpointRegister + j));
  }
  return n;
}

template <typename T>
const T* field(const std::vector<rtde::Value>& values, const rtde::Recipe& recipe,
               std::string_view name) {
  return std::get_if<T>(&values[recipe.index(name)]);
}

}  // namespace

const char* robotModeName(int mode) {
  static constexpr const char* kNames[] = {"DISCONNECTED", "CONFIRM_SAFETY", "BOOTING",
                                           "POWER_OFF",    "POWER_ON",       "IDLE",
                                           "BACKDRIVE",    "RUNNING",        "UPDATING_FIRMWARE"};
  if (mode == -1) return "NO_CONTROLLER";
  return mode >= 0 && mode <= 8 ? kNames[mode] : "UNKNOWN";
}

const char* safetyModeName(int mode) {
  static constexpr const char* kNames[] = {"NORMAL",
                                           "REDUCED",
                                           "PROTECTIVE_STOP",
                                           "RECOVERY",
                                           "SAFEGUARD_STOP",
                                           "SYSTEM_EMERGENCY_STOP",
                                           "ROBOT_EMERGENCY_STOP",
                                           "VIOLATION",
                                           "FAULT",
                                           "VALIDATE_JOINT_ID",
                                           "UNDEFINED_SAFETY_MODE",
                                           "AUTOMATIC_MODE_SAFEGUARD_STOP",
                                           "SYSTEM_THREE_POSITION_ENABLING_STOP"};
  return mode >= 1 && mode <= 13 ? kNames[mode - 1] : "UNKNOWN";
}

Expected<void> UrArm::Impl::openRtde() {
  const auto& o = options;
  auto client = RtdeClient::connect(o.host, o.rtde_port, o.connect_timeout_s,
                                    [this](const rtde::TextMessage& m) { onText(m); });
  if (!client) return std::unexpected(client.error());
  if (auto ok = (*client)->negotiate(o.connect_timeout_s); !ok) return ok;
  auto v = (*client)->controllerVersion(o.connect_timeout_s);
  if (!v) return std::unexpected(v.error());
  if (v->major < 5) {
    spdlog::warn("UR controller software {}.{}: this driver is written for e-Series (5.x)",
                 v->major, v->minor);
  }
  auto out = (*client)->setupOutputs(o.frequency_hz, kOutputs, o.connect_timeout_s);
  if (!out) return std::unexpected(out.error());
  auto in = (*client)->setupInputs(inputNames(), o.connect_timeout_s);
  if (!in) return std::unexpected(in.error());
  if (auto ok = (*client)->start(o.connect_timeout_s); !ok) return ok;
  {
    std::lock_guard lock(mutex);
    version = fmt::format("{}.{}.{}.{}", v->major, v->minor, v->bugfix, v->build);
    outputs = *out;
    inputs = *in;
    rtde = std::move(*client);
    connected = true;
    have_state = false;
    status.packages = 0;
  }
  quit = false;
  stream = std::thread([this] { runStream(); });
  return {};
}

void UrArm::Impl::stopStream() {
  quit = true;
  if (rtde) rtde->shutdown();
  if (stream.joinable()) stream.join();
}

void UrArm::Impl::onText(const rtde::TextMessage& m) {
  // Controllers can flood: log at most a few per second, keep the last error for faults.
  static thread_local auto window = std::chrono::steady_clock::now();
  static thread_local int in_window = 0, dropped = 0;
  const auto now = std::chrono::steady_clock::now();
  if (now - window > std::chrono::seconds(1)) {
    if (dropped > 0) spdlog::warn("UR controller: {} more messages not logged", dropped);
    window = now;
    in_window = dropped = 0;
  }
  if (m.level != rtde::TextMessage::Level::kInfo) {
    std::lock_guard lock(mutex);
    last_message = m.message.substr(0, 300);
  }
  if (++in_window > 20) {
    ++dropped;
    return;
  }
  const auto level = m.level == rtde::TextMessage::Level::kInfo      ? spdlog::level::info
                     : m.level == rtde::TextMessage::Level::kWarning ? spdlog::level::warn
                                                                     : spdlog::level::err;
  spdlog::log(level, "UR controller ({}, {}): {}", m.source, rtde::toString(m.level), m.message);
}

void UrArm::Impl::runStream() {
  while (!quit) {
    auto values = rtde->receiveData(options.state_timeout_s);
    if (!values) {
      if (quit) return;
      std::lock_guard lock(mutex);
      connected = false;
      latch({hw::FaultKind::kCommunication,
             fmt::format("lost the controller's RTDE stream: {}", values.error().message)});
      finishMotion(hw::ExecutionResult::Status::kFaulted);
      changed.notify_all();
      return;
    }
    onPackage(*values);
  }
}

hw::Fault UrArm::Impl::faultFromState() const {
  const int s = status.safety_mode;
  const std::string why = last_message.empty() ? "" : ": " + last_message;
  const auto named = [&](const char* what) {
    return fmt::format("{} (safety mode {}){}", what, safetyModeName(s), why);
  };
  if (s == safety_mode::kProtectiveStop)
    return {hw::FaultKind::kProtectiveStop, named("protective stop")};
  if (s == safety_mode::kSafeguardStop || s == safety_mode::kAutomaticModeSafeguardStop ||
      s == safety_mode::kThreePositionEnablingStop) {
    return {hw::FaultKind::kProtectiveStop, named("safeguard stop")};
  }
  if (s == safety_mode::kRobotEmergencyStop || s == safety_mode::kSystemEmergencyStop) {
    return {hw::FaultKind::kEmergencyStop, named("emergency stop")};
  }
  if (s == safety_mode::kViolation)
    return {hw::FaultKind::kLimitViolation, named("safety violation")};
  if (s == safety_mode::kFault) return {hw::FaultKind::kDevice, named("safety fault")};
  if (!program_expected) return {};
  if (status.robot_mode != robot_mode::kRunning) {
    return {hw::FaultKind::kDevice, fmt::format("the arm is not running (robot mode {}){}",
                                                robotModeName(status.robot_mode), why)};
  }
  if (echo == kWatchdogTripped) {
    return {hw::FaultKind::kCommunication,
            "the control program stopped the arm: it missed the driver's heartbeat"};
  }
  if (status.runtime_state != runtime_state::kPlaying) {
    return {hw::FaultKind::kDevice, fmt::format("the control program stopped{}", why)};
  }
  return {};
}

void UrArm::Impl::latch(hw::Fault f) {
  if (fault.active() || !f.active()) return;
  spdlog::error("UR arm fault ({}): {}", hw::toString(f.kind), f.message);
  fault = std::move(f);
}

void UrArm::Impl::finishMotion(hw::ExecutionResult::Status s) {
  if (!motion || motion->done) return;
  motion->done = true;
  motion->result.status = s;
  motion->result.final_state = state;
  if (s == hw::ExecutionResult::Status::kFaulted) motion->result.fault = fault;
}

void UrArm::Impl::onPackage(const std::vector<rtde::Value>& values) {
  std::vector<rtde::Value> command;
  {
    std::lock_guard lock(mutex);
    const double t = *field<double>(values, outputs, "timestamp");
    const auto& q = *field<std::array<double, 6>>(values, outputs, "actual_q");
    const auto& qd = *field<std::array<double, 6>>(values, outputs, "actual_qd");
    state.q = Eigen::Map<const JointVector>(q.data());
    state.qd = Eigen::Map<const JointVector>(qd.data());
    state.stamp_s = t;
    have_state = true;
    status.controller_time_s = t;
    status.tcp_pose = *field<std::array<double, 6>>(values, outputs, "actual_TCP_pose");
    status.robot_mode = *field<std::int32_t>(values, outputs, "robot_mode");
    status.safety_mode = *field<std::int32_t>(values, outputs, "safety_mode");
    status.safety_status_bits = *field<std::uint32_t>(values, outputs, "safety_status_bits");
    status.runtime_state = *field<std::uint32_t>(values, outputs, "runtime_state");
    echo = *field<std::int32_t>(values, outputs, outputs.names.back());
    ++status.packages;
    latch(faultFromState());

    ServoMode mode = ServoMode::kHold;
    JointVector setpoint = state.q;
    const bool resting = state.qd.cwiseAbs().maxCoeff() < 1e-3;
    if (fault.active()) {
      finishMotion(hw::ExecutionResult::Status::kFaulted);
    } else if (motion && !motion->done) {
      Motion& m = *motion;
      if (stop_requested || (m.cancel != nullptr && m.cancel->load())) m.stopping = true;
      if (m.stopping) {
        mode = ServoMode::kStop;
        if (++m.stop_cycles > 2 && resting) finishMotion(hw::ExecutionResult::Status::kCanceled);
      } else {
        if (!m.t0_s) m.t0_s = t;
        const double along = t - *m.t0_s + options.program.period_s;
        setpoint = hw::sampleTrajectory(m.trajectory, along);
        mode = ServoMode::kServo;
        if (along >= m.duration_s) {
          const JointVector& goal = m.trajectory.points.back().q;
          if ((goal - state.q).cwiseAbs().maxCoeff() < options.goal_tolerance_rad && resting) {
            finishMotion(hw::ExecutionResult::Status::kCompleted);
          } else if (along > m.duration_s + options.settle_timeout_s) {
            latch({hw::FaultKind::kDevice,
                   fmt::format("the arm did not settle on the trajectory's end within {} s "
                               "(off by {:.4f} rad)",
                               options.settle_timeout_s, (goal - state.q).cwiseAbs().maxCoeff())});
            finishMotion(hw::ExecutionResult::Status::kFaulted);
            mode = ServoMode::kStop;
          }
        }
      }
    } else if (stop_requested) {
      mode = ServoMode::kStop;
    }
    beat = beat >= (1 << 30) ? 1 : beat + 1;
    command = {rtde::Value(beat), rtde::Value(static_cast<std::int32_t>(mode))};
    for (int j = 0; j < kArmDof; ++j) command.emplace_back(setpoint[j]);
  }
  changed.notify_all();
  if (auto ok = rtde->send(command, options.state_timeout_s); !ok && !quit) {
    spdlog::warn("UR arm: sending the setpoint failed: {}", ok.error().message);
  }
}

UrArm::UrArm(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

UrArm::~UrArm() {
  // Stop the program, so the arm does not wait out the watchdog; best effort.
  if (impl_->dashboard) (void)impl_->dashboard->command("stop", 1.0);
  impl_->stopStream();
}

Expected<hw::JointState> UrArm::jointState() {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->have_state) {
    return fail(ErrorCode::kUnavailable, "the UR controller has sent no state yet");
  }
  if (!impl_->connected) {
    return fail(ErrorCode::kUnavailable,
                "the UR controller's RTDE stream is lost; reset the cell to reconnect");
  }
  return impl_->state;
}

Expected<hw::ExecutionResult> UrArm::execute(const hw::JointTrajectory& trajectory,
                                             const std::atomic<bool>* cancel) {
  Impl& s = *impl_;
  if (auto ok = hw::checkTrajectory(trajectory, s.options.limits); !ok) {
    return std::unexpected(ok.error());
  }
  std::unique_lock lock(s.mutex);
  if (s.fault.active()) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("arm is in fault ({}); reset it before moving", s.fault.message));
  }
  if (!s.connected || !s.have_state) {
    return fail(ErrorCode::kUnavailable, "the UR controller's RTDE stream is not up");
  }
  if ((trajectory.points.front().q - s.state.q).cwiseAbs().maxCoeff() >
      s.options.start_tolerance_rad) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("trajectory does not start at the arm's current joint state (within "
                            "{} rad)",
                            s.options.start_tolerance_rad));
  }
  s.stop_requested = false;
  s.motion.emplace();
  s.motion->trajectory = trajectory;
  s.motion->cancel = cancel;
  s.motion->duration_s = hw::trajectoryDuration(trajectory);
  s.changed.wait(lock, [&] { return s.motion->done; });
  hw::ExecutionResult result = s.motion->result;
  s.motion.reset();
  return result;
}

void UrArm::stop() { impl_->stop_requested = true; }

hw::Fault UrArm::fault() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->fault;
}

UrStatus UrArm::status() const {
  std::lock_guard lock(impl_->mutex);
  UrStatus s = impl_->status;
  s.controller_version = impl_->version;
  return s;
}

}  // namespace rfgrasp::drivers::ur
