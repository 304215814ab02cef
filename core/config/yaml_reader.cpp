#include "core/config/yaml_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace rfgrasp::config {

void ErrorSink::report(const std::string& key_path, const std::string& what) {
  if (error) return;  // the first problem is the one to fix first
  error = Error{ErrorCode::kInvalidArgument, fmt::format("{}: {}: {}", file, key_path, what)};
}

NumberCheck positive() {
  return [](double v) { return v > 0.0 ? std::string() : std::string("a positive number"); };
}
NumberCheck nonNegative() {
  return [](double v) { return v >= 0.0 ? std::string() : std::string("a number >= 0"); };
}
NumberCheck inRange(double lo, double hi) {
  return [lo, hi](double v) {
    return (v >= lo && v <= hi) ? std::string() : fmt::format("a number in [{}, {}]", lo, hi);
  };
}

namespace {
std::string scalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}
}  // namespace

MapReader::MapReader(ErrorSink& sink, const YAML::Node& node, std::string path)
    : sink_(sink), node_(node), path_(std::move(path)) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    sink_.report(path_.empty() ? "(top level)" : path_,
                 fmt::format("expected a mapping of keys, got {}", scalarText(node_)));
    node_ = YAML::Node();
  }
}

std::string MapReader::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void MapReader::report(const std::string& key, const std::string& what) {
  sink_.report(keyPath(key), what);
}

bool MapReader::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  const YAML::Node& map = node_;
  return map[key].IsDefined() && !map[key].IsNull();
}

std::optional<YAML::Node> MapReader::get(const std::string& key) {
  used_.insert(key);
  if (!node_.IsMap()) return std::nullopt;
  const YAML::Node& map = node_;  // const access: operator[] must not insert the key
  YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  return n;
}

double MapReader::number(const std::string& key, double fallback, const NumberCheck& check) {
  const auto found = get(key);
  if (!found) return fallback;
  const YAML::Node& n = *found;
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    const std::string expected = check ? check(std::nan("")) : std::string("a number");
    report(key, fmt::format("expected {}, got '{}'", expected.empty() ? "a number" : expected,
                            scalarText(n)));
    return fallback;
  }
  if (check) {
    if (std::string expected = check(v); !expected.empty()) {
      report(key, fmt::format("expected {}, got '{}'", expected, n.Scalar()));
      return fallback;
    }
  }
  return v;
}

int MapReader::integer(const std::string& key, int fallback, const NumberCheck& check) {
  const auto found = get(key);
  if (!found) return fallback;
  const YAML::Node& n = *found;
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
    report(key, fmt::format("expected a whole number, got '{}'", scalarText(n)));
    return fallback;
  }
  if (check) {
    if (std::string expected = check(v); !expected.empty()) {
      report(key, fmt::format("expected {}, got '{}'", expected, n.Scalar()));
      return fallback;
    }
  }
  return v;
}

bool MapReader::boolean(const std::string& key, bool fallback) {
  const auto found = get(key);
  if (!found) return fallback;
  const YAML::Node& n = *found;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    report(key, fmt::format("expected true or false, got '{}'", scalarText(n)));
    return fallback;
  }
  return v;
}

std::string MapReader::string(const std::string& key, const std::string& fallback) {
  const auto found = get(key);
  if (!found) return fallback;
  const YAML::Node& n = *found;
  if (!n.IsScalar()) {
    report(key, fmt::format("expected a string, got {}", scalarText(n)));
    return fallback;
  }
  return n.Scalar();
}

std::string MapReader::choice(const std::string& key, const std::string& fallback,
                              const std::vector<std::string>& choices) {
  const std::string v = string(key, fallback);
  for (const auto& c : choices) {
    if (c == v) return v;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  report(key, fmt::format("expected one of {}, got '{}'", list, v));
  return fallback;
}

std::vector<double> MapReader::numbers(const std::string& key, const std::vector<double>& fallback,
                                       std::size_t n) {
  const auto found = get(key);
  if (!found) return fallback;
  const YAML::Node& node = *found;
  const std::string expected =
      n == 0 ? std::string("a list of numbers") : fmt::format("a list of {} numbers", n);
  if (!node.IsSequence() || (n != 0 && node.size() != n)) {
    report(key, fmt::format("expected {}, got {}", expected,
                            node.IsSequence() ? fmt::format("{} entries", node.size())
                                              : "'" + scalarText(node) + "'"));
    return fallback;
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    double v = 0.0;
    if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], v) || !std::isfinite(v)) {
      report(fmt::format("{}[{}]", key, i),
             fmt::format("expected a number, got '{}'", scalarText(node[i])));
      return fallback;
    }
    out.push_back(v);
  }
  return out;
}

geometry::Vec3 MapReader::vec3(const std::string& key, const geometry::Vec3& fallback) {
  const auto v = numbers(key, {fallback.x(), fallback.y(), fallback.z()}, 3);
  return {v[0], v[1], v[2]};
}

geometry::Pose MapReader::pose(const std::string& key, const geometry::Pose& fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  MapReader p = child(key);
  const geometry::Vec3 xyz = p.vec3("xyz", fallback.translation());
  const geometry::Vec3 rpy = p.vec3("rpy", geometry::rpyFromRotation(fallback.linear()));
  p.finish();
  return geometry::poseFromXyzRpy(xyz, rpy);
}

YAML::Node MapReader::raw(const std::string& key) {
  return get(key).value_or(YAML::Node(YAML::NodeType::Undefined));
}

MapReader MapReader::child(const std::string& key) {
  return MapReader(sink_, get(key).value_or(YAML::Node(YAML::NodeType::Undefined)), keyPath(key));
}

std::vector<std::pair<std::string, YAML::Node>> MapReader::sequence(const std::string& key) {
  std::vector<std::pair<std::string, YAML::Node>> out;
  const auto found = get(key);
  if (!found) return out;
  const YAML::Node& n = *found;
  if (!n.IsSequence()) {
    report(key, fmt::format("expected a list, got '{}'", scalarText(n)));
    return out;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(fmt::format("{}[{}]", keyPath(key), i), n[i]);
  }
  return out;
}

void MapReader::finish() {
  if (!node_.IsMap()) return;
  std::string known;
  for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
  for (const auto& kv : node_) {
    // A key that is itself a map or a list (`{[a]: 1}`) is no key of ours.
    if (!kv.first.IsScalar()) {
      sink_.report(path_.empty() ? "(top level)" : path_,
                   fmt::format("expected plain keys, got '{}'", scalarText(kv.first)));
      return;
    }
    const std::string k = kv.first.Scalar();
    if (!used_.contains(k)) {
      report(k, fmt::format("unknown key (known keys here: {})", known.empty() ? "none" : known));
      return;
    }
  }
}

Expected<YAML::Node> parseYaml(const std::string& text, const std::string& source_name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp reports syntax errors by exception; turn them into an error value here.
    return fail(ErrorCode::kParse, fmt::format("{}: line {}, column {}: {}", source_name,
                                               e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

Expected<YAML::Node> loadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::kNotFound, fmt::format("{}: cannot open the file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parseYaml(ss.str(), path);
}

std::string resolvePath(const std::string& base_dir, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

}  // namespace rfgrasp::config
