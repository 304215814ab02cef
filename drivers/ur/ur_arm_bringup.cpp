// UrArm's start-up and reset: the dashboard steps and the control program.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "drivers/ur/ur_arm.hpp"
#include "drivers/ur/ur_arm_impl.hpp"

namespace rfgrasp::drivers::ur {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// "Robotmode: RUNNING" -> "RUNNING"
std::string valueOf(const std::string& answer) {
  const auto colon = answer.find(": ");
  return colon == std::string::npos ? answer : answer.substr(colon + 2);
}

Expected<void> timedOut(const std::string& step, const std::string& last) {
  return fail(ErrorCode::kUnavailable,
              fmt::format("UR reset: {} timed out; the controller last answered '{}'", step, last));
}

}  // namespace

Expected<std::string> UrArm::Impl::dash(const std::string& command) {
  // A dashboard connection that broke is opened again once.
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!dashboard) {
      auto d =
          DashboardClient::connect(options.host, options.dashboard_port, options.connect_timeout_s);
      if (!d) return std::unexpected(d.error());
      dashboard = std::move(*d);
    }
    auto answer = dashboard->command(command, options.dashboard_timeout_s);
    if (answer) return answer;
    dashboard.reset();
    if (attempt == 1 || answer.error().code == ErrorCode::kUnavailable) {
      return std::unexpected(answer.error());
    }
  }
  return fail(ErrorCode::kInternal, "unreachable");
}

Expected<void> UrArm::Impl::waitRobotMode(int mode, Clock::time_point deadline) {
  std::string last;
  while (Clock::now() < deadline) {
    auto a = dash("robotmode");
    if (!a) return std::unexpected(a.error());
    last = *a;
    if (valueOf(last) == robotModeName(mode)) return {};
    std::this_thread::sleep_for(20ms);
  }
  return timedOut(fmt::format("waiting for robot mode {}", robotModeName(mode)), last);
}

Expected<void> UrArm::Impl::clearSafetyStop(Clock::time_point deadline) {
  auto s = dash("safetystatus");
  if (!s) return std::unexpected(s.error());
  const std::string mode = valueOf(*s);
  if (mode == "NORMAL" || mode == "REDUCED") return {};
  if (mode.find("EMERGENCY_STOP") != std::string::npos) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("UR reset: the emergency stop is still engaged ('{}'): release it, "
                            "then reset",
                            *s));
  }
  if (mode == "VIOLATION" || mode == "FAULT") {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("UR reset: the controller reports a safety {} ('{}'): inspect the "
                            "robot, then restart safety on the teach pendant",
                            mode, *s));
  }
  if (mode != "PROTECTIVE_STOP") {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("UR reset: the controller's safety status is '{}'; clear it on the "
                            "teach pendant",
                            *s));
  }
  if (auto p = dash("close safety popup"); !p) return std::unexpected(p.error());
  std::string last;
  // The controller refuses the unlock for 5 s after the stop; ask again until it agrees.
  while (Clock::now() < deadline) {
    auto a = dash("unlock protective stop");
    if (!a) return std::unexpected(a.error());
    last = *a;
    if (last.starts_with("Protective stop releasing")) {
      // Released once the controller says so: a program sent before that is refused.
      while (Clock::now() < deadline) {
        auto now = dash("safetystatus");
        if (!now) return std::unexpected(now.error());
        if (valueOf(*now) == "NORMAL") return {};
        last = *now;
        std::this_thread::sleep_for(20ms);
      }
      return timedOut("waiting for the protective stop's release", last);
    }
    if (last.find("5s") == std::string::npos && last.find("5 s") == std::string::npos) {
      return fail(ErrorCode::kFailedPrecondition,
                  fmt::format("UR reset: 'unlock protective stop' was refused: '{}'", last));
    }
    std::this_thread::sleep_for(100ms);
  }
  return timedOut("unlocking the protective stop", last);
}

Expected<void> UrArm::Impl::powerUp(Clock::time_point deadline) {
  auto m = dash("robotmode");
  if (!m) return std::unexpected(m.error());
  const std::string mode = valueOf(*m);
  if (mode == "RUNNING") return {};
  if (mode == "POWER_OFF") {
    auto a = dash("power on");
    if (!a) return std::unexpected(a.error());
    if (!a->starts_with("Powering on")) {
      return fail(ErrorCode::kFailedPrecondition,
                  fmt::format("UR reset: 'power on' was refused: '{}'", *a));
    }
    if (auto ok = waitRobotMode(robot_mode::kIdle, deadline); !ok) return ok;
  } else if (mode != "IDLE" && mode != "POWER_ON") {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("UR reset: the arm is in robot mode {} and cannot be powered up from "
                            "there ('{}')",
                            mode, *m));
  }
  auto b = dash("brake release");
  if (!b) return std::unexpected(b.error());
  if (!b->starts_with("Brake releasing")) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("UR reset: 'brake release' was refused: '{}'", *b));
  }
  return waitRobotMode(robot_mode::kRunning, deadline);
}

Expected<void> UrArm::Impl::startProgram(Clock::time_point deadline) {
  {
    std::lock_guard lock(mutex);
    program_expected = false;
    fault = {};
    last_message.clear();
  }
  // A controller still settling from a reset (a protective stop being released, brakes going
  // off) refuses a program for a moment: send it again, every second, until the deadline.
  bool started = false;
  while (!started) {
    std::int32_t sent_at = 0;
    {
      std::lock_guard lock(mutex);
      sent_at = beat;
    }
    auto script = TcpStream::connect(options.host, options.script_port, options.connect_timeout_s);
    if (!script) return std::unexpected(script.error().withContext("UR secondary interface"));
    if (auto ok = script->writeAll(controlProgram(options.program), options.connect_timeout_s);
        !ok) {
      return std::unexpected(ok.error().withContext("sending the control program"));
    }
    script->shutdown();
    std::unique_lock lock(mutex);
    const auto attempt_end = std::min(deadline, Clock::now() + std::chrono::seconds(1));
    // Running: the controller plays it, and it has echoed a heartbeat sent after it was sent.
    started = changed.wait_until(lock, attempt_end, [&] {
      const std::int64_t since = static_cast<std::int64_t>(echo) - sent_at;
      return fault.active() || !connected ||
             (status.runtime_state == runtime_state::kPlaying && since > 0 && since < (1 << 29));
    });
    if (fault.active()) {
      return fail(ErrorCode::kFailedPrecondition,
                  fmt::format("UR: the control program did not start: {}", fault.message));
    }
    if (!connected || (!started && Clock::now() >= deadline)) {
      return fail(
          ErrorCode::kUnavailable,
          fmt::format("UR: the control program did not start{}",
                      last_message.empty() ? "" : ": the controller said '" + last_message + "'"));
    }
    if (started) program_expected = true;
  }
  return {};
}

Expected<std::unique_ptr<UrArm>> UrArm::connect(const UrArmOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (auto ok = impl->openRtde(); !ok) return std::unexpected(ok.error());
  std::unique_ptr<UrArm> arm(new UrArm(std::move(impl)));
  Impl& s = *arm->impl_;
  auto remote = s.dash("is in remote control");
  if (!remote) return std::unexpected(remote.error());
  if (*remote == "false") {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("the UR controller at {} is in local control: switch it to Remote "
                            "Control on the teach pendant",
                            options.host));
  }
  if (options.power_on_at_start) {
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options.reset_timeout_s));
    auto safe = s.dash("safetystatus");
    if (!safe) return std::unexpected(safe.error());
    if (valueOf(*safe) == "NORMAL" || valueOf(*safe) == "REDUCED") {
      if (auto ok = s.powerUp(deadline); !ok) return std::unexpected(ok.error());
    }
  }
  // A safety stop or a powered-off arm found here is a fault to reset, not a start-up failure.
  if (auto ok = arm->resetFault(); !ok) {
    std::lock_guard lock(s.mutex);
    s.fault = {hw::FaultKind::kDevice, ok.error().message};
    spdlog::error("UR arm: {}", ok.error().message);
  }
  return arm;
}

Expected<void> UrArm::resetFault() {
  Impl& s = *impl_;
  std::lock_guard reset(s.reset_mutex);
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(s.options.reset_timeout_s));
  bool connected = false;
  {
    std::lock_guard lock(s.mutex);
    connected = s.connected;
  }
  if (!connected) {
    s.stopStream();
    s.rtde.reset();
    if (auto ok = s.openRtde(); !ok) return ok;
  }
  if (auto ok = s.clearSafetyStop(deadline); !ok) return ok;
  if (auto ok = s.powerUp(deadline); !ok) return ok;
  {
    std::lock_guard lock(s.mutex);
    if (!s.fault.active() && s.program_expected &&
        s.status.runtime_state == runtime_state::kPlaying) {
      return {};  // nothing to do: the program runs
    }
  }
  if (auto ok = s.startProgram(deadline); !ok) return ok;
  spdlog::info("UR arm: control program running (controller {})", s.version);
  return {};
}

}  // namespace rfgrasp::drivers::ur
