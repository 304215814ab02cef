// The scenario loader: any YAML text gives a scene or an error; an accepted scene written back
// as YAML reads back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/scene/scenario_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto scene = rfgrasp::sim::parseScenario(text, "fuzz.yaml");
  if (!scene) {
    if (scene.error().message.empty()) __builtin_trap();
    return 0;
  }
  auto back = rfgrasp::sim::parseScenario(rfgrasp::sim::toYaml(*scene), "again.yaml");
  if (!back) __builtin_trap();
  return 0;
}
