#include "sim/ur_emulator/urscript_builtins.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace rfgrasp::sim::urscript {
namespace {

using Args = std::vector<Value>;
using Kind = ScriptError::Kind;

/// A float result, refused when it is not finite (URScript has no NaN or infinity).
ScriptExpected<Value> finite(double v, std::string_view function, int line) {
  if (!std::isfinite(v)) {
    return scriptFail(Kind::kRuntime, line,
                      fmt::format("{}: the result is not a number", function));
  }
  return Value(v);
}

/// A float builtin of one argument.
Builtin unary(std::string name, double (*f)(double)) {
  return {1, 1, false, [name, f](Args& a, int line) -> ScriptExpected<Value> {
            auto x = numberArg(a, 0, name, line);
            if (!x) return std::unexpected(x.error());
            return finite(f(*x), name, line);
          }};
}

/// floor/ceil: URScript returns an int.
Builtin rounding(std::string name, double (*f)(double)) {
  return {1, 1, false, [name, f](Args& a, int line) -> ScriptExpected<Value> {
            auto x = numberArg(a, 0, name, line);
            if (!x) return std::unexpected(x.error());
            const double r = f(*x);
            if (!(r >= -2147483648.0 && r <= 2147483647.0)) {
              return scriptFail(Kind::kRuntime, line, name + ": the result does not fit an int");
            }
            return Value(static_cast<std::int32_t>(r));
          }};
}

Builtin minMax(std::string name, bool is_max) {
  return {2, 2, false, [name, is_max](Args& a, int line) -> ScriptExpected<Value> {
            auto x = numberArg(a, 0, name, line);
            auto y = numberArg(a, 1, name, line);
            if (!x) return std::unexpected(x.error());
            if (!y) return std::unexpected(y.error());
            const bool first = is_max ? *x >= *y : *x <= *y;
            return first ? a[0] : a[1];
          }};
}

}  // namespace

void BuiltinTable::add(std::string name, Builtin builtin) {
  builtins_[std::move(name)] = std::move(builtin);
}

const Builtin* BuiltinTable::find(std::string_view name) const {
  auto it = builtins_.find(name);
  return it == builtins_.end() ? nullptr : &it->second;
}

ScriptExpected<double> numberArg(const Args& args, std::size_t index, std::string_view function,
                                 int line) {
  if (index >= args.size() || !args[index].isNumber()) {
    return scriptFail(Kind::kRuntime, line,
                      fmt::format("{}: argument {} must be a number, not {}", function, index + 1,
                                  index < args.size() ? typeName(args[index]) : "missing"));
  }
  return args[index].asNumber();
}

ScriptExpected<std::int32_t> intArg(const Args& args, std::size_t index, std::string_view function,
                                    int line) {
  if (index >= args.size() || !args[index].isInt()) {
    return scriptFail(Kind::kRuntime, line,
                      fmt::format("{}: argument {} must be an int, not {}", function, index + 1,
                                  index < args.size() ? typeName(args[index]) : "missing"));
  }
  return args[index].asInt();
}

void addPureBuiltins(BuiltinTable& table) {
  table.add("abs", {1, 1, false, [](Args& a, int line) -> ScriptExpected<Value> {
                      if (a[0].isInt()) {
                        if (a[0].asInt() == INT32_MIN) {
                          return scriptFail(Kind::kRuntime, line, "abs: int overflow");
                        }
                        return Value(static_cast<std::int32_t>(std::abs(a[0].asInt())));
                      }
                      auto x = numberArg(a, 0, "abs", line);
                      if (!x) return std::unexpected(x.error());
                      return Value(std::abs(*x));
                    }});
  table.add("floor", rounding("floor", [](double x) { return std::floor(x); }));
  table.add("ceil", rounding("ceil", [](double x) { return std::ceil(x); }));
  table.add("sin", unary("sin", [](double x) { return std::sin(x); }));
  table.add("cos", unary("cos", [](double x) { return std::cos(x); }));
  table.add("tan", unary("tan", [](double x) { return std::tan(x); }));
  table.add("d2r", unary("d2r", [](double x) { return x * std::numbers::pi / 180.0; }));
  table.add("r2d", unary("r2d", [](double x) { return x * 180.0 / std::numbers::pi; }));
  table.add("sqrt", {1, 1, false, [](Args& a, int line) -> ScriptExpected<Value> {
                       auto x = numberArg(a, 0, "sqrt", line);
                       if (!x) return std::unexpected(x.error());
                       if (*x < 0.0) {
                         return scriptFail(Kind::kRuntime, line,
                                           fmt::format("sqrt: argument {} is negative", *x));
                       }
                       return Value(std::sqrt(*x));
                     }});
  table.add("pow", {2, 2, false, [](Args& a, int line) -> ScriptExpected<Value> {
                      auto x = numberArg(a, 0, "pow", line);
                      auto y = numberArg(a, 1, "pow", line);
                      if (!x) return std::unexpected(x.error());
                      if (!y) return std::unexpected(y.error());
                      return finite(std::pow(*x, *y), "pow", line);
                    }});
  table.add("atan2", {2, 2, false, [](Args& a, int line) -> ScriptExpected<Value> {
                        auto y = numberArg(a, 0, "atan2", line);
                        auto x = numberArg(a, 1, "atan2", line);
                        if (!x) return std::unexpected(x.error());
                        if (!y) return std::unexpected(y.error());
                        return Value(std::atan2(*y, *x));
                      }});
  table.add("norm", {1, 1, false, [](Args& a, int line) -> ScriptExpected<Value> {
                       if (a[0].isNumber()) return Value(std::abs(a[0].asNumber()));
                       if (!a[0].isList()) {
                         return scriptFail(
                             Kind::kRuntime, line,
                             fmt::format("norm: cannot take the norm of a {}", typeName(a[0])));
                       }
                       double sum = 0.0;
                       for (const Value& v : a[0].asList()) {
                         if (!v.isNumber()) {
                           return scriptFail(Kind::kRuntime, line,
                                             "norm: every list item must be a number");
                         }
                         sum += v.asNumber() * v.asNumber();
                       }
                       return Value(std::sqrt(sum));
                     }});
  table.add("min", minMax("min", false));
  table.add("max", minMax("max", true));
  table.add("to_str", {1, 1, false,
                       [](Args& a, int) -> ScriptExpected<Value> { return Value(format(a[0])); }});
  table.add("str_cat", {2, 2, false, [](Args& a, int) -> ScriptExpected<Value> {
                          return Value(format(a[0]) + format(a[1]));
                        }});
  table.add("str_len", {1, 1, false, [](Args& a, int line) -> ScriptExpected<Value> {
                          if (!a[0].isString()) {
                            return scriptFail(Kind::kRuntime, line, "str_len: needs a string");
                          }
                          return Value(static_cast<std::int32_t>(a[0].asString().size()));
                        }});
  table.add("get_list_length", {1, 1, false, [](Args& a, int line) -> ScriptExpected<Value> {
                                  if (!a[0].isList()) {
                                    return scriptFail(Kind::kRuntime, line,
                                                      "get_list_length: needs a list");
                                  }
                                  return Value(static_cast<std::int32_t>(a[0].asList().size()));
                                }});
}

}  // namespace rfgrasp::sim::urscript
