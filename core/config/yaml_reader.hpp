#pragma once
// Reads a YAML mapping into plain structs, keeping the first problem found with the file and the
// full key path ("cell.yaml: camera.intrinsics.fx_px: expected a positive number, got '-3'").
// Unknown keys are errors too, so a misspelt key never silently falls back to a default.
//
//   ErrorSink sink("cell.yaml");
//   MapReader camera(sink, root["camera"], "camera");
//   cfg.frame_timeout_s = camera.number("frame_timeout_s", cfg.frame_timeout_s, positive);
//   camera.finish();                       // flags keys nobody asked for
//   if (sink.error) return std::unexpected(*sink.error);

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::config {

/// Collects the first error of a whole document.
struct ErrorSink {
  explicit ErrorSink(std::string file_name) : file(std::move(file_name)) {}
  void report(const std::string& key_path, const std::string& what);
  std::string file;
  std::optional<Error> error;
};

/// A check on a number: returns an empty string when fine, else what was expected.
using NumberCheck = std::function<std::string(double)>;
NumberCheck positive();
NumberCheck nonNegative();
NumberCheck inRange(double lo, double hi);

class MapReader {
 public:
  /// `node` may be undefined or null (all keys then take their defaults); anything else than a
  /// mapping is an error.
  MapReader(ErrorSink& sink, const YAML::Node& node, std::string path);

  [[nodiscard]] bool has(const std::string& key) const;
  double number(const std::string& key, double fallback, const NumberCheck& check = {});
  int integer(const std::string& key, int fallback, const NumberCheck& check = {});
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  /// One of `choices`; the error lists them.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& choices);
  /// A list of exactly `n` numbers (n = 0: any length).
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              std::size_t n);
  geometry::Vec3 vec3(const std::string& key, const geometry::Vec3& fallback);
  /// A pose written as {xyz: [x, y, z], rpy: [r, p, y]} (URDF convention).
  geometry::Pose pose(const std::string& key, const geometry::Pose& fallback);
  /// The raw node (marks the key as used), e.g. for plugin parameters passed on as text.
  YAML::Node raw(const std::string& key);
  /// A nested mapping.
  MapReader child(const std::string& key);
  /// Elements of a sequence (empty when absent); each element's path is key[i].
  std::vector<std::pair<std::string, YAML::Node>> sequence(const std::string& key);
  /// Reports keys present in the node that no accessor asked for.
  void finish();

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] ErrorSink& sink() { return sink_; }
  /// Reports an error at `key` under this mapping.
  void report(const std::string& key, const std::string& what);

 private:
  std::string keyPath(const std::string& key) const;
  std::optional<YAML::Node> get(const std::string& key);

  ErrorSink& sink_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

/// Parses YAML text; a syntax error names the file, line and column.
Expected<YAML::Node> parseYaml(const std::string& text, const std::string& source_name);
/// Reads and parses a YAML file.
Expected<YAML::Node> loadYamlFile(const std::string& path);

/// Resolves `path` against `base_dir` unless it is absolute or empty.
std::string resolvePath(const std::string& base_dir, const std::string& path);

}  // namespace rfgrasp::config
