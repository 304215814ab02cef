#pragma once
// A tree-walking interpreter of compiled URScript programs. It runs on the caller's thread:
// builtins that take controller time (sync, servoj, ...) are where the controller runs its
// control cycles, so the program advances exactly as fast as controller time does.

#include <map>
#include <string>
#include <unordered_map>

#include "sim/ur_emulator/urscript_ast.hpp"
#include "sim/ur_emulator/urscript_builtins.hpp"

namespace rfgrasp::sim::urscript {

struct InterpreterOptions {
  /// A program that runs more statements than this without a call that takes time is stopped
  /// with "infinite loop detected" (the controller would otherwise never get its cycle).
  int max_statements_without_time = 20000;
  int max_call_depth = 64;
};

/// Runs one program once. Variable scoping follows URScript: variables assigned at the top
/// level of the outermost def are the program's (visible in nested defs); a nested def's
/// assignments are local unless the name is declared `global` in it.
///
/// Semantics the emulator chose where the URScript manual leaves them open: int arithmetic
/// wraps at 32 bits; `/` always gives a float; `%` of ints truncates toward zero like C;
/// conditions, `and`, `or` and `not` need bools; `==` between different types is False.
class Interpreter {
 public:
  Interpreter(const Program& program, const BuiltinTable& builtins,
              InterpreterOptions options = {});

  enum class Outcome { kFinished, kHalted };
  /// Runs the program to its end or `halt`. Errors: kRuntime (naming the line) or kAborted
  /// (a builtin reported that the controller stopped the program).
  ScriptExpected<Outcome> run();

  /// The program's variables (after run(); for tests).
  [[nodiscard]] const std::map<std::string, Value>& globals() const { return globals_; }

 private:
  enum class Flow { kNormal, kReturn, kHalt, kBreak, kContinue };
  struct Frame {
    const FunctionDef* fn = nullptr;
    bool is_main = false;
    std::unordered_map<std::string, Value> locals;
    Value result;
  };

  ScriptExpected<Flow> exec(const Block& block, Frame& frame);
  ScriptExpected<Flow> exec(const Stmt& stmt, Frame& frame);
  ScriptExpected<Flow> assign(const Stmt& stmt, Frame& frame);
  ScriptExpected<Value> eval(const Expr& expr, Frame& frame);
  ScriptExpected<Value> call(const Expr& expr, Frame& frame);
  ScriptExpected<Value> callUser(const FunctionDef& fn, std::vector<Value> args, int line);
  ScriptExpected<Value> lookup(const std::string& name, const Frame& frame, int line) const;
  ScriptExpected<bool> condition(const Expr& expr, Frame& frame, const char* what);
  /// Counts one statement (or loop test) toward the infinite-loop limit.
  ScriptExpected<void> tick(int line);

  const Program& program_;
  const BuiltinTable& builtins_;
  InterpreterOptions options_;
  std::map<std::string, Value> globals_;
  int statements_without_time_ = 0;
  int depth_ = 0;
  bool halted_ = false;
};

}  // namespace rfgrasp::sim::urscript
