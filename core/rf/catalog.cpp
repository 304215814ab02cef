#include "core/rf/catalog.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <fstream>
#include <sstream>

#include "core/rf/epc.hpp"

namespace rfgrasp::rf {
namespace {

Expected<void> validatePattern(std::string_view pattern) {
  std::string_view body = pattern;
  const bool prefix = !body.empty() && body.back() == '*';
  if (prefix) body.remove_suffix(1);
  if (body.empty() && !prefix) {
    return fail(ErrorCode::kInvalidArgument, "EPC pattern is empty");
  }
  for (std::size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    if (c != '?' && !std::isxdigit(static_cast<unsigned char>(c))) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("EPC pattern '{}' has '{}' at position {}; expected hex digits, "
                              "'?' or a final '*'",
                              pattern, c, i));
    }
  }
  if (body.size() > 24 || (!prefix && body.size() != 24)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("EPC pattern '{}' has {} digits; expected 24, or at most 24 followed "
                            "by '*'",
                            pattern, body.size()));
  }
  return {};
}

}  // namespace

bool matchesEpcPattern(std::string_view pattern, const hw::Epc& epc) {
  const std::string hex = toHex(epc);
  std::string_view body = pattern;
  const bool prefix = !body.empty() && body.back() == '*';
  if (prefix) body.remove_suffix(1);
  if (body.size() > hex.size() || (!prefix && body.size() != hex.size())) return false;
  for (std::size_t i = 0; i < body.size(); ++i) {
    if (body[i] == '?') continue;
    if (std::toupper(static_cast<unsigned char>(body[i])) != hex[i]) return false;
  }
  return true;
}

Expected<void> ClassCatalog::add(ClassRule rule) {
  if (rule.class_name.empty()) return fail(ErrorCode::kInvalidArgument, "class name is empty");
  if (rule.gtin.empty() == rule.epc_pattern.empty()) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("class '{}' needs exactly one of gtin and epc_pattern", rule.class_name));
  }
  if (!rule.gtin.empty()) {
    if (auto ok = validateGtin14(rule.gtin); !ok) return ok;
  } else if (auto ok = validatePattern(rule.epc_pattern); !ok) {
    return ok;
  }
  rules_.push_back(std::move(rule));
  return {};
}

std::optional<std::string> ClassCatalog::classify(const hw::Epc& epc) const {
  if (auto sgtin = decodeSgtin96(epc)) {
    const std::string gtin = sgtin->gtin14();
    for (const auto& r : rules_) {
      if (!r.gtin.empty() && r.gtin == gtin) return r.class_name;
    }
  }
  for (const auto& r : rules_) {
    if (!r.epc_pattern.empty() && matchesEpcPattern(r.epc_pattern, epc)) return r.class_name;
  }
  return std::nullopt;
}

Expected<ClassCatalog> parseClassCatalog(std::string_view yaml_text, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    return fail(ErrorCode::kParse, fmt::format("{}: not valid YAML: {}", source, e.what()));
  }
  const auto classes = root["classes"];
  if (!classes || !classes.IsSequence()) {
    return fail(
        ErrorCode::kParse,
        fmt::format("{}: key 'classes' must be a list of {{name, gtin | epc_pattern}}", source));
  }
  ClassCatalog catalog;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const auto entry = classes[i];
    const std::string where = fmt::format("{}: classes[{}]", source, i);
    if (!entry.IsMap()) return fail(ErrorCode::kParse, where + ": expected a map");
    ClassRule rule;
    try {
      for (const auto& kv : entry) {
        const auto key = kv.first.as<std::string>();
        if (key == "name") {
          rule.class_name = kv.second.as<std::string>();
        } else if (key == "gtin") {
          rule.gtin = kv.second.as<std::string>();
        } else if (key == "epc_pattern") {
          rule.epc_pattern = kv.second.as<std::string>();
        } else {
          return fail(
              ErrorCode::kParse,
              fmt::format("{}: unknown key '{}'; expected name, gtin or epc_pattern", where, key));
        }
      }
    } catch (const YAML::Exception& e) {
      return fail(ErrorCode::kParse,
                  fmt::format("{}: expected string values ({})", where, e.what()));
    }
    if (auto ok = catalog.add(std::move(rule)); !ok) {
      return std::unexpected(Error{ErrorCode::kParse, where + ": " + ok.error().message});
    }
  }
  return catalog;
}

Expected<ClassCatalog> loadClassCatalog(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::kNotFound, fmt::format("{}: cannot open file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parseClassCatalog(ss.str(), path);
}

}  // namespace rfgrasp::rf
