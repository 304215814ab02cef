#include "sim/ur_emulator/urscript_value.hpp"

#include <fmt/format.h>

namespace rfgrasp::sim::urscript {

const char* typeName(const Value& value) {
  switch (value.v.index()) {
    case 0:
      return "none";
    case 1:
      return "bool";
    case 2:
      return "int";
    case 3:
      return "float";
    case 4:
      return "string";
    default:
      return "list";
  }
}

std::string format(const Value& value) {
  if (value.isNone()) return "None";
  if (value.isBool()) return value.asBool() ? "True" : "False";
  if (value.isInt()) return std::to_string(value.asInt());
  if (value.isFloat()) return fmt::format("{}", std::get<double>(value.v));
  if (value.isString()) return value.asString();
  std::string out = "[";
  const auto& list = value.asList();
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (i > 0) out += ", ";
    out += format(list[i]);
  }
  return out + "]";
}

std::string ScriptError::describe() const {
  const char* what = kind == Kind::kCompile   ? "Compile error"
                     : kind == Kind::kRuntime ? "Runtime error"
                                              : "Program stopped";
  if (line > 0) return fmt::format("{} on line {}: {}", what, line, message);
  return fmt::format("{}: {}", what, message);
}

}  // namespace rfgrasp::sim::urscript
