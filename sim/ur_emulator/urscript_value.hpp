#pragma once
// URScript values and the errors a script can raise, shared by the parser and the interpreter.

#include <cstdint>
#include <expected>
#include <string>
#include <variant>
#include <vector>

namespace rfgrasp::sim::urscript {

/// A URScript value: none (a function that returns nothing), bool, 32-bit int, float, string or
/// list. Lists are values: assignment copies them.
struct Value {
  using List = std::vector<Value>;
  std::variant<std::monostate, bool, std::int32_t, double, std::string, List> v;

  // Implicit on purpose: builtins return plain C++ values as script values.
  Value() = default;
  Value(bool b) : v(b) {}
  Value(std::int32_t i) : v(i) {}
  Value(double d) : v(d) {}
  Value(std::string s) : v(std::move(s)) {}
  Value(List l) : v(std::move(l)) {}

  [[nodiscard]] bool isNone() const { return std::holds_alternative<std::monostate>(v); }
  [[nodiscard]] bool isBool() const { return std::holds_alternative<bool>(v); }
  [[nodiscard]] bool isInt() const { return std::holds_alternative<std::int32_t>(v); }
  [[nodiscard]] bool isFloat() const { return std::holds_alternative<double>(v); }
  [[nodiscard]] bool isNumber() const { return isInt() || isFloat(); }
  [[nodiscard]] bool isString() const { return std::holds_alternative<std::string>(v); }
  [[nodiscard]] bool isList() const { return std::holds_alternative<List>(v); }
  [[nodiscard]] bool asBool() const { return std::get<bool>(v); }
  [[nodiscard]] std::int32_t asInt() const { return std::get<std::int32_t>(v); }
  /// An int or float as a double (callers check isNumber() first).
  [[nodiscard]] double asNumber() const {
    return isInt() ? static_cast<double>(asInt()) : std::get<double>(v);
  }
  [[nodiscard]] const std::string& asString() const { return std::get<std::string>(v); }
  [[nodiscard]] const List& asList() const { return std::get<List>(v); }
  [[nodiscard]] List& asList() { return std::get<List>(v); }
};

/// The type's name as error messages print it ("int", "float", "list", ...).
const char* typeName(const Value& value);
/// The value as to_str() and textmsg() print it: 3, 0.5, True, [1, 2.5], text.
std::string format(const Value& value);

/// What went wrong in a script, and where (line 0: no line applies).
struct ScriptError {
  enum class Kind {
    kCompile,  ///< the program was refused before it ran
    kRuntime,  ///< the program stopped on an error while running
    kAborted,  ///< the controller stopped the program (not the program's fault)
  };
  Kind kind = Kind::kRuntime;
  int line = 0;
  std::string message;
  /// "Compile error on line 3: unknown function 'foo'" (or "Runtime error on line ...").
  [[nodiscard]] std::string describe() const;
};

template <typename T>
using ScriptExpected = std::expected<T, ScriptError>;

/// Shorthand for a failed ScriptExpected.
inline std::unexpected<ScriptError> scriptFail(ScriptError::Kind kind, int line,
                                               std::string message) {
  return std::unexpected(ScriptError{kind, line, std::move(message)});
}

}  // namespace rfgrasp::sim::urscript
