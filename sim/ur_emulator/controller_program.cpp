// The controller's side of URScript: compiling and running a submitted program, and the
// builtins that touch the robot (registers, motion, time, textmsg).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "sim/ur_emulator/controller.hpp"
#include "sim/ur_emulator/urscript_parser.hpp"

namespace rfgrasp::sim {
namespace {

using urscript::Builtin;
using urscript::ScriptError;
using urscript::ScriptExpected;
using urscript::Value;
using Args = std::vector<Value>;

std::unexpected<ScriptError> runtimeError(int line, std::string message) {
  return urscript::scriptFail(ScriptError::Kind::kRuntime, line, std::move(message));
}

Value jointList(const JointVector& q) {
  Value::List l;
  for (int j = 0; j < kArmDof; ++j) l.emplace_back(q[j]);
  return Value(std::move(l));
}

/// A register address argument within [0, count).
ScriptExpected<std::size_t> address(const Args& a, std::string_view function, int count, int line) {
  auto addr = urscript::intArg(a, 0, function, line);
  if (!addr) return std::unexpected(addr.error());
  if (*addr < 0 || *addr >= count) {
    return runtimeError(
        line, fmt::format("{}: address {} is outside [0, {}]", function, *addr, count - 1));
  }
  return static_cast<std::size_t>(*addr);
}

/// The number of whole cycles a duration takes (at least one).
int cyclesFor(double t_s) {
  return std::max(1, static_cast<int>(std::lround(t_s / Controller::kCyclePeriod_s)));
}

}  // namespace

std::optional<std::string> Controller::refusal() const {
  if (!remote_control_) {
    return "Script refused: the robot is in local control; switch it to remote control to run "
           "programs sent by a client";
  }
  if (robot_mode_ != UrRobotMode::kRunning) {
    return fmt::format(
        "Script refused: the robot is {} (not RUNNING); power it on and release "
        "the brakes first",
        toString(robot_mode_));
  }
  if (safety_mode_ != UrSafetyMode::kNormal) {
    return fmt::format("Script refused: the robot is in {}; clear it first",
                       toString(safety_mode_));
  }
  return std::nullopt;
}

void Controller::runProgram(const std::string& text) {
  auto program = urscript::compile(text, builtins_);
  if (!program) {
    last_error_ = program.error().describe();
    emit(UrMessageLevel::kException, *last_error_, program.error().line);
    return;
  }
  if (auto why = refusal()) {
    last_error_ = *why;
    emit(UrMessageLevel::kError, *why);
    return;
  }
  program_name_ = program->name;
  program_running_ = true;
  abort_program_ = false;
  runtime_state_ = UrRuntimeState::kPlaying;
  urscript::Interpreter interpreter(*program, builtins_, options_.interpreter);
  auto result = interpreter.run();
  program_running_ = false;
  abort_program_ = false;
  motion_ = Motion::kNone;
  runtime_state_ = UrRuntimeState::kStopped;
  if (!result && result.error().kind != ScriptError::Kind::kAborted) {
    last_error_ = result.error().describe();
    emit(UrMessageLevel::kException, *last_error_, result.error().line);
  }
  publish();  // the stop is visible even when no cycle follows (shutdown)
}

ScriptExpected<void> Controller::programCycles(int count, int line) {
  for (int i = 0; i < count; ++i) {
    if (abort_program_ || stop_) break;
    cycle();
  }
  motion_ = Motion::kNone;
  if (abort_program_ || stop_) {
    return urscript::scriptFail(ScriptError::Kind::kAborted, line, "stopped by the controller");
  }
  return {};
}

void Controller::addControllerBuiltins() {
  auto& b = builtins_;
  const int n = UrRegisters::kCount, bits = UrRegisters::kBitCount;
  b.add("read_input_integer_register",
        {1, 1, false, [this, n](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "read_input_integer_register", n, line);
           if (!i) return std::unexpected(i.error());
           return Value(regs_.input_int[*i]);
         }});
  b.add("read_input_float_register",
        {1, 1, false, [this, n](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "read_input_float_register", n, line);
           if (!i) return std::unexpected(i.error());
           return Value(regs_.input_double[*i]);
         }});
  b.add("read_input_boolean_register",
        {1, 1, false, [this, bits](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "read_input_boolean_register", bits, line);
           if (!i) return std::unexpected(i.error());
           return Value(static_cast<bool>(regs_.input_bits[*i]));
         }});
  b.add("read_output_integer_register",
        {1, 1, false, [this, n](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "read_output_integer_register", n, line);
           if (!i) return std::unexpected(i.error());
           return Value(regs_.output_int[*i]);
         }});
  b.add("read_output_float_register",
        {1, 1, false, [this, n](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "read_output_float_register", n, line);
           if (!i) return std::unexpected(i.error());
           return Value(regs_.output_double[*i]);
         }});
  b.add("write_output_integer_register",
        {2, 2, false, [this, n](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "write_output_integer_register", n, line);
           if (!i) return std::unexpected(i.error());
           auto v = urscript::intArg(a, 1, "write_output_integer_register", line);
           if (!v) return std::unexpected(v.error());
           regs_.output_int[*i] = *v;
           return Value();
         }});
  b.add("write_output_float_register",
        {2, 2, false, [this, n](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "write_output_float_register", n, line);
           if (!i) return std::unexpected(i.error());
           auto v = urscript::numberArg(a, 1, "write_output_float_register", line);
           if (!v) return std::unexpected(v.error());
           regs_.output_double[*i] = *v;
           return Value();
         }});
  b.add("write_output_boolean_register",
        {2, 2, false, [this, bits](Args& a, int line) -> ScriptExpected<Value> {
           auto i = address(a, "write_output_boolean_register", bits, line);
           if (!i) return std::unexpected(i.error());
           if (!a[1].isBool())
             return runtimeError(line, "write_output_boolean_register: needs a bool");
           regs_.output_bits[*i] = a[1].asBool();
           return Value();
         }});
  b.add("get_actual_joint_positions",
        {0, 0, false, [this](Args&, int) -> ScriptExpected<Value> { return jointList(joint_.q); }});
  b.add("get_actual_joint_speeds", {0, 0, false, [this](Args&, int) -> ScriptExpected<Value> {
                                      return jointList(joint_.qd);
                                    }});
  b.add("get_target_joint_positions", {0, 0, false, [this](Args&, int) -> ScriptExpected<Value> {
                                         return jointList(command_q_);
                                       }});
  b.add("is_steady", {0, 0, false, [this](Args&, int) -> ScriptExpected<Value> {
                        return Value(joint_.qd.cwiseAbs().maxCoeff() < 1e-6);
                      }});
  b.add("textmsg", {1, 2, false, [this](Args& a, int) -> ScriptExpected<Value> {
                      std::string text = urscript::format(a[0]);
                      if (a.size() > 1) text += urscript::format(a[1]);
                      emit(UrMessageLevel::kInfo, std::move(text), -1, false);
                      return Value();
                    }});
  b.add("sync", {0, 0, true, [this](Args&, int line) -> ScriptExpected<Value> {
                   auto ok = programCycles(1, line);
                   if (!ok) return std::unexpected(ok.error());
                   return Value();
                 }});
  b.add("sleep", {1, 1, true, [this](Args& a, int line) -> ScriptExpected<Value> {
                    auto t = urscript::numberArg(a, 0, "sleep", line);
                    if (!t) return std::unexpected(t.error());
                    if (*t < 0.0) return runtimeError(line, "sleep: the time is negative");
                    auto ok = programCycles(cyclesFor(*t), line);
                    if (!ok) return std::unexpected(ok.error());
                    return Value();
                  }});
  b.add("stopj", {1, 1, true, [this](Args& a, int line) -> ScriptExpected<Value> {
                    auto dec = urscript::numberArg(a, 0, "stopj", line);
                    if (!dec) return std::unexpected(dec.error());
                    if (!(*dec > 0.0)) {
                      return runtimeError(line, "stopj: the deceleration must be positive");
                    }
                    stop_deceleration_rad_s2_ = *dec;
                    // Decelerate until at rest, at least one cycle.
                    do {
                      motion_ = Motion::kStop;
                      auto ok = programCycles(1, line);
                      if (!ok) return std::unexpected(ok.error());
                    } while (joint_.qd.cwiseAbs().maxCoeff() > 1e-6);
                    return Value();
                  }});
  b.add("servoj", {1, 6, true, [this](Args& a, int line) -> ScriptExpected<Value> {
                     if (!a[0].isList() || a[0].asList().size() != kArmDof) {
                       return runtimeError(line, "servoj: q must be a list of 6 joint positions");
                     }
                     JointVector q;
                     for (int j = 0; j < kArmDof; ++j) {
                       const Value& v = a[0].asList()[static_cast<std::size_t>(j)];
                       if (!v.isNumber()) return runtimeError(line, "servoj: q must be numbers");
                       q[j] = v.asNumber();
                     }
                     // a and v are unused by servoj, as on the real controller.
                     double t = 0.002, lookahead = 0.1, gain = 300.0;
                     for (std::size_t i = 1; i < a.size(); ++i) {
                       auto x = urscript::numberArg(a, i, "servoj", line);
                       if (!x) return std::unexpected(x.error());
                       if (i == 3) t = *x;
                       if (i == 4) lookahead = *x;
                       if (i == 5) gain = *x;
                     }
                     if (t < 0.0) return runtimeError(line, "servoj: t is negative");
                     if (lookahead < 0.03 || lookahead > 0.2) {
                       return runtimeError(line, fmt::format("servoj: lookahead_time {} is "
                                                             "outside [0.03, 0.2] s",
                                                             lookahead));
                     }
                     if (gain < 100.0 || gain > 2000.0) {
                       return runtimeError(
                           line, fmt::format("servoj: gain {} is outside [100, 2000]", gain));
                     }
                     // The setpoint follows the target as a first-order lag whose time constant
                     // is lookahead_time * 100 / gain (at least one cycle): more lookahead
                     // smooths more, more gain follows tighter.
                     const double tau_s = lookahead * 100.0 / gain;
                     servo_gain_per_cycle_ = std::min(1.0, kCyclePeriod_s / tau_s);
                     servo_target_ = q;
                     const int count = cyclesFor(t);
                     for (int i = 0; i < count; ++i) {
                       motion_ = Motion::kServo;
                       auto ok = programCycles(1, line);
                       if (!ok) return std::unexpected(ok.error());
                     }
                     return Value();
                   }});
}

}  // namespace rfgrasp::sim
