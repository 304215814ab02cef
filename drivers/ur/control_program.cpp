#include "drivers/ur/control_program.hpp"

#include <fmt/format.h>

namespace rfgrasp::drivers::ur {

std::string controlProgram(const ControlProgramOptions& o) {
  std::string q = "[";
  for (int j = 0; j < 6; ++j) {
    q += fmt::format("{}read_input_float_register({})", j == 0 ? "" : ", ", kSetpointRegister + j);
  }
  q += "]";
  return fmt::format(
      R"(def {name}():
  textmsg("rfgrasp control program started")
  last_beat = read_input_integer_register({beat})
  missed = 0
  while True:
    beat = read_input_integer_register({beat})
    if beat == last_beat:
      missed = missed + 1
    else:
      missed = 0
      last_beat = beat
    end
    if missed > {watchdog}:
      write_output_integer_register({echo}, {tripped})
      textmsg("rfgrasp: the driver's heartbeat stopped; stopping the arm")
      stopj({decel})
      halt
    end
    mode = read_input_integer_register({mode})
    if mode == {servo}:
      q = {q}
      servoj(q, 0, 0, {period}, {lookahead}, {gain})
    elif mode == {stop}:
      stopj({decel})
    else:
      sync()
    end
    write_output_integer_register({echo}, beat)
  end
end
)",
      fmt::arg("name", kControlProgramName), fmt::arg("beat", kHeartbeatRegister),
      fmt::arg("mode", kModeRegister), fmt::arg("echo", kEchoRegister),
      fmt::arg("tripped", kWatchdogTripped), fmt::arg("watchdog", o.watchdog_cycles),
      fmt::arg("decel", o.stop_deceleration_rad_s2), fmt::arg("q", q),
      fmt::arg("servo", static_cast<int>(ServoMode::kServo)),
      fmt::arg("stop", static_cast<int>(ServoMode::kStop)), fmt::arg("period", o.period_s),
      fmt::arg("lookahead", o.lookahead_s), fmt::arg("gain", o.gain));
}

}  // namespace rfgrasp::drivers::ur
