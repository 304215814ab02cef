#pragma once
// The URScript compiler: source text to a Program, refusing what the subset does not cover.

#include <string_view>

#include "sim/ur_emulator/urscript_ast.hpp"
#include "sim/ur_emulator/urscript_builtins.hpp"

namespace rfgrasp::sim::urscript {

/// Compiles a script: either one outermost `def name(): ... end` (its nested defs are
/// functions) or bare statements (an unnamed program). Every call must name a def of the
/// program or an entry of `builtins`, with an argument count it accepts. Errors are kCompile
/// and name the line: syntax errors, unknown functions, wrong argument counts, statements
/// outside the subset (threads, `for`, secondary programs), nesting deeper than 100.
ScriptExpected<Program> compile(std::string_view source, const BuiltinTable& builtins);

}  // namespace rfgrasp::sim::urscript
