#pragma once
// The table of URScript builtin functions a program may call. The interpreter knows none by
// itself: the controller adds the ones touching the robot (registers, motion, textmsg), and
// addPureBuiltins() the ones that compute (math, strings, lists).

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sim/ur_emulator/urscript_value.hpp"

namespace rfgrasp::sim::urscript {

struct Builtin {
  int min_args = 0;
  int max_args = 0;
  /// True for calls that take controller time (sync, servoj, sleep, ...): they reset the
  /// interpreter's count of statements run without time passing.
  bool consumes_time = false;
  /// Called with min_args..max_args evaluated arguments and the caller's line; an error
  /// stops the program (kRuntime) or tells it to unwind (kAborted).
  std::function<ScriptExpected<Value>(std::vector<Value>& args, int line)> fn;
};

class BuiltinTable {
 public:
  void add(std::string name, Builtin builtin);
  [[nodiscard]] const Builtin* find(std::string_view name) const;

 private:
  std::map<std::string, Builtin, std::less<>> builtins_;
};

/// abs, floor, ceil, sqrt, pow, sin, cos, tan, atan2, d2r, r2d, norm, min, max, to_str,
/// str_cat, str_len, get_list_length.
void addPureBuiltins(BuiltinTable& table);

/// A runtime error for argument `index` (0-based) of `function` that is not a number.
ScriptExpected<double> numberArg(const std::vector<Value>& args, std::size_t index,
                                 std::string_view function, int line);
/// Same for an int argument (a register address).
ScriptExpected<std::int32_t> intArg(const std::vector<Value>& args, std::size_t index,
                                    std::string_view function, int line);

}  // namespace rfgrasp::sim::urscript
