#include "sim/ur_emulator/urscript_interpreter.hpp"

#include <fmt/format.h>

#include <cmath>

namespace rfgrasp::sim::urscript {
namespace {

using Kind = ScriptError::Kind;

std::unexpected<ScriptError> runtimeError(int line, std::string message) {
  return scriptFail(Kind::kRuntime, line, std::move(message));
}

const char* symbol(BinaryOp op) {
  switch (op) {
    case BinaryOp::kAdd:
      return "+";
    case BinaryOp::kSub:
      return "-";
    case BinaryOp::kMul:
      return "*";
    case BinaryOp::kDiv:
      return "/";
    case BinaryOp::kMod:
      return "%";
    case BinaryOp::kEq:
      return "==";
    case BinaryOp::kNe:
      return "!=";
    case BinaryOp::kLt:
      return "<";
    case BinaryOp::kLe:
      return "<=";
    case BinaryOp::kGt:
      return ">";
    case BinaryOp::kGe:
      return ">=";
    case BinaryOp::kAnd:
      return "and";
    case BinaryOp::kOr:
      return "or";
  }
  return "?";
}

bool equal(const Value& a, const Value& b) {
  if (a.isNumber() && b.isNumber()) {
    if (a.isInt() && b.isInt()) return a.asInt() == b.asInt();
    return a.asNumber() == b.asNumber();
  }
  if (a.v.index() != b.v.index()) return false;
  if (a.isList()) {
    const auto &x = a.asList(), &y = b.asList();
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!equal(x[i], y[i])) return false;
    }
    return true;
  }
  if (a.isBool()) return a.asBool() == b.asBool();
  if (a.isString()) return a.asString() == b.asString();
  return true;  // both none
}

/// Arithmetic and ordering of two numbers (the caller handles ==, !=, and, or).
ScriptExpected<Value> arithmetic(BinaryOp op, const Value& a, const Value& b, int line) {
  if (!a.isNumber() || !b.isNumber()) {
    return runtimeError(line, fmt::format("operator {} cannot combine {} and {}", symbol(op),
                                          typeName(a), typeName(b)));
  }
  const bool ints = a.isInt() && b.isInt();
  const double x = a.asNumber(), y = b.asNumber();
  switch (op) {
    case BinaryOp::kLt:
      return Value(x < y);
    case BinaryOp::kLe:
      return Value(x <= y);
    case BinaryOp::kGt:
      return Value(x > y);
    case BinaryOp::kGe:
      return Value(x >= y);
    case BinaryOp::kDiv:
      if (y == 0.0) return runtimeError(line, "division by zero");
      return Value(x / y);
    case BinaryOp::kMod:
      if (y == 0.0) return runtimeError(line, "modulo by zero");
      if (ints) {
        if (a.asInt() == INT32_MIN && b.asInt() == -1) return Value(std::int32_t{0});
        return Value(static_cast<std::int32_t>(a.asInt() % b.asInt()));
      }
      return Value(std::fmod(x, y));
    default:
      break;
  }
  if (ints) {
    const std::int64_t i = a.asInt(), j = b.asInt();
    const std::int64_t r = op == BinaryOp::kAdd ? i + j : op == BinaryOp::kSub ? i - j : i * j;
    return Value(static_cast<std::int32_t>(static_cast<std::uint32_t>(r)));  // wraps at 32 bits
  }
  const double r = op == BinaryOp::kAdd ? x + y : op == BinaryOp::kSub ? x - y : x * y;
  if (!std::isfinite(r)) return runtimeError(line, "the result is not a finite number");
  return Value(r);
}

}  // namespace

Interpreter::Interpreter(const Program& program, const BuiltinTable& builtins,
                         InterpreterOptions options)
    : program_(program), builtins_(builtins), options_(options) {}

ScriptExpected<Interpreter::Outcome> Interpreter::run() {
  globals_.clear();
  statements_without_time_ = 0;
  depth_ = 0;
  halted_ = false;
  Frame frame;
  frame.fn = program_.main.get();
  frame.is_main = true;
  auto flow = exec(frame.fn->body, frame);
  if (!flow) {
    if (halted_) return Outcome::kHalted;
    return std::unexpected(flow.error());
  }
  if (*flow == Flow::kHalt) return Outcome::kHalted;
  if (*flow == Flow::kBreak || *flow == Flow::kContinue) {
    return runtimeError(frame.fn->line, "break or continue outside a loop");
  }
  return Outcome::kFinished;
}

ScriptExpected<void> Interpreter::tick(int line) {
  if (++statements_without_time_ > options_.max_statements_without_time) {
    return runtimeError(line, fmt::format("infinite loop detected: {} statements ran without "
                                          "using controller time (call sync() in the loop)",
                                          options_.max_statements_without_time));
  }
  return {};
}

ScriptExpected<Interpreter::Flow> Interpreter::exec(const Block& block, Frame& frame) {
  for (const Stmt& s : block) {
    auto flow = exec(s, frame);
    if (!flow || *flow != Flow::kNormal) return flow;
  }
  return Flow::kNormal;
}

ScriptExpected<bool> Interpreter::condition(const Expr& expr, Frame& frame, const char* what) {
  auto v = eval(expr, frame);
  if (!v) return std::unexpected(v.error());
  if (!v->isBool()) {
    return runtimeError(expr.line,
                        fmt::format("the {} condition is a {}, not a bool", what, typeName(*v)));
  }
  return v->asBool();
}

ScriptExpected<Interpreter::Flow> Interpreter::exec(const Stmt& s, Frame& frame) {
  if (auto ok = tick(s.line); !ok) return std::unexpected(ok.error());
  switch (s.kind) {
    case Stmt::Kind::kDef:
      return Flow::kNormal;
    case Stmt::Kind::kExpr: {
      auto v = eval(*s.value, frame);
      if (!v) return std::unexpected(v.error());
      return Flow::kNormal;
    }
    case Stmt::Kind::kAssign:
      return assign(s, frame);
    case Stmt::Kind::kIf:
      for (std::size_t i = 0; i < s.conditions.size(); ++i) {
        auto c = condition(*s.conditions[i], frame, "if");
        if (!c) return std::unexpected(c.error());
        if (*c) return exec(s.blocks[i], frame);
      }
      if (s.blocks.size() > s.conditions.size()) return exec(s.blocks.back(), frame);
      return Flow::kNormal;
    case Stmt::Kind::kWhile:
      while (true) {
        auto c = condition(*s.conditions[0], frame, "while");
        if (!c) return std::unexpected(c.error());
        if (!*c) return Flow::kNormal;
        auto flow = exec(s.blocks[0], frame);
        if (!flow) return flow;
        if (*flow == Flow::kBreak) return Flow::kNormal;
        if (*flow == Flow::kReturn || *flow == Flow::kHalt) return flow;
        if (auto ok = tick(s.line); !ok) return std::unexpected(ok.error());
      }
    case Stmt::Kind::kReturn:
      if (s.value) {
        auto v = eval(*s.value, frame);
        if (!v) return std::unexpected(v.error());
        frame.result = std::move(*v);
      }
      return Flow::kReturn;
    case Stmt::Kind::kHalt:
      return Flow::kHalt;
    case Stmt::Kind::kBreak:
      return Flow::kBreak;
    case Stmt::Kind::kContinue:
      return Flow::kContinue;
  }
  return Flow::kNormal;
}

ScriptExpected<Interpreter::Flow> Interpreter::assign(const Stmt& s, Frame& frame) {
  if (!s.value) return Flow::kNormal;  // a bare `global x` / `local x` declaration
  auto v = eval(*s.value, frame);
  if (!v) return std::unexpected(v.error());
  const bool to_global =
      s.scope == Stmt::Scope::kGlobal ||
      (s.scope == Stmt::Scope::kDefault &&
       (frame.fn->globals.contains(s.name) || (frame.is_main && !frame.locals.contains(s.name))));
  Value* target = nullptr;
  if (s.indices.empty()) {
    (to_global ? globals_[s.name] : frame.locals[s.name]) = std::move(*v);
    return Flow::kNormal;
  }
  if (to_global) {
    auto it = globals_.find(s.name);
    if (it != globals_.end()) target = &it->second;
  } else if (auto it = frame.locals.find(s.name); it != frame.locals.end()) {
    target = &it->second;
  }
  if (target == nullptr) {
    return runtimeError(s.line, fmt::format("variable '{}' is not defined", s.name));
  }
  for (const ExprPtr& index_expr : s.indices) {
    auto index = eval(*index_expr, frame);
    if (!index) return std::unexpected(index.error());
    if (!target->isList()) {
      return runtimeError(s.line, fmt::format("cannot index a {}", typeName(*target)));
    }
    if (!index->isInt()) return runtimeError(s.line, "a list index must be an int");
    auto& list = target->asList();
    if (index->asInt() < 0 || static_cast<std::size_t>(index->asInt()) >= list.size()) {
      return runtimeError(s.line, fmt::format("index {} is out of range for a list of {}",
                                              index->asInt(), list.size()));
    }
    target = &list[static_cast<std::size_t>(index->asInt())];
  }
  *target = std::move(*v);
  return Flow::kNormal;
}

ScriptExpected<Value> Interpreter::lookup(const std::string& name, const Frame& frame,
                                          int line) const {
  if (auto it = frame.locals.find(name); it != frame.locals.end()) return it->second;
  if (auto it = globals_.find(name); it != globals_.end()) return it->second;
  return runtimeError(line, fmt::format("variable '{}' is not defined", name));
}

ScriptExpected<Value> Interpreter::eval(const Expr& e, Frame& frame) {
  switch (e.kind) {
    case Expr::Kind::kLiteral:
      return e.literal;
    case Expr::Kind::kName:
      return lookup(e.name, frame, e.line);
    case Expr::Kind::kList: {
      Value::List items;
      for (const ExprPtr& item : e.args) {
        auto v = eval(*item, frame);
        if (!v) return v;
        items.push_back(std::move(*v));
      }
      return Value(std::move(items));
    }
    case Expr::Kind::kIndex: {
      auto list = eval(*e.args[0], frame);
      if (!list) return list;
      auto index = eval(*e.args[1], frame);
      if (!index) return index;
      if (!list->isList()) {
        return runtimeError(e.line, fmt::format("cannot index a {}", typeName(*list)));
      }
      if (!index->isInt()) return runtimeError(e.line, "a list index must be an int");
      const auto& items = list->asList();
      if (index->asInt() < 0 || static_cast<std::size_t>(index->asInt()) >= items.size()) {
        return runtimeError(e.line, fmt::format("index {} is out of range for a list of {}",
                                                index->asInt(), items.size()));
      }
      return items[static_cast<std::size_t>(index->asInt())];
    }
    case Expr::Kind::kCall:
      return call(e, frame);
    case Expr::Kind::kUnary: {
      auto v = eval(*e.args[0], frame);
      if (!v) return v;
      if (e.unary == UnaryOp::kNot) {
        if (!v->isBool()) {
          return runtimeError(e.line, fmt::format("'not' needs a bool, not {}", typeName(*v)));
        }
        return Value(!v->asBool());
      }
      if (v->isInt()) {
        return Value(static_cast<std::int32_t>(0u - static_cast<std::uint32_t>(v->asInt())));
      }
      if (v->isFloat()) return Value(-v->asNumber());
      return runtimeError(e.line, fmt::format("cannot negate a {}", typeName(*v)));
    }
    case Expr::Kind::kBinary: {
      auto lhs = eval(*e.args[0], frame);
      if (!lhs) return lhs;
      if (e.binary == BinaryOp::kAnd || e.binary == BinaryOp::kOr) {
        if (!lhs->isBool()) {
          return runtimeError(
              e.line, fmt::format("'{}' needs bools, not {}", symbol(e.binary), typeName(*lhs)));
        }
        // Short-circuit: the right side runs only when it decides.
        if (lhs->asBool() == (e.binary == BinaryOp::kOr)) return lhs;
        auto rhs = eval(*e.args[1], frame);
        if (!rhs) return rhs;
        if (!rhs->isBool()) {
          return runtimeError(
              e.line, fmt::format("'{}' needs bools, not {}", symbol(e.binary), typeName(*rhs)));
        }
        return rhs;
      }
      auto rhs = eval(*e.args[1], frame);
      if (!rhs) return rhs;
      if (e.binary == BinaryOp::kEq) return Value(equal(*lhs, *rhs));
      if (e.binary == BinaryOp::kNe) return Value(!equal(*lhs, *rhs));
      return arithmetic(e.binary, *lhs, *rhs, e.line);
    }
  }
  return Value();
}

ScriptExpected<Value> Interpreter::call(const Expr& e, Frame& frame) {
  std::vector<Value> args;
  args.reserve(e.args.size());
  for (const ExprPtr& a : e.args) {
    auto v = eval(*a, frame);
    if (!v) return v;
    args.push_back(std::move(*v));
  }
  const FunctionDef* fn = e.name == program_.main->name ? program_.main.get() : nullptr;
  if (auto it = program_.functions.find(e.name); it != program_.functions.end()) {
    fn = it->second.get();
  }
  if (fn != nullptr) return callUser(*fn, std::move(args), e.line);
  const Builtin* b = builtins_.find(e.name);
  if (b == nullptr) return runtimeError(e.line, fmt::format("unknown function '{}'", e.name));
  auto result = b->fn(args, e.line);
  if (b->consumes_time) statements_without_time_ = 0;
  return result;
}

ScriptExpected<Value> Interpreter::callUser(const FunctionDef& fn, std::vector<Value> args,
                                            int line) {
  if (depth_ >= options_.max_call_depth) {
    return runtimeError(line, fmt::format("calls nested deeper than {} (endless recursion?)",
                                          options_.max_call_depth));
  }
  Frame frame;
  frame.fn = &fn;
  for (std::size_t i = 0; i < fn.params.size() && i < args.size(); ++i) {
    frame.locals[fn.params[i]] = std::move(args[i]);
  }
  ++depth_;
  auto flow = exec(fn.body, frame);
  --depth_;
  if (!flow) return std::unexpected(flow.error());
  if (*flow == Flow::kHalt) {
    halted_ = true;  // unwinds every caller; run() reports kHalted
    return scriptFail(Kind::kAborted, line, "halt");
  }
  if (*flow == Flow::kBreak || *flow == Flow::kContinue) {
    return runtimeError(line, fmt::format("break or continue outside a loop in {}()", fn.name));
  }
  return std::move(frame.result);
}

}  // namespace rfgrasp::sim::urscript
