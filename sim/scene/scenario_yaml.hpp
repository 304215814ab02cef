#pragma once
// Scenario files: YAML <-> Scene. The format is documented in configs/scenarios/README.md.
// Errors name the file, the entry (e.g. "objects[3].size") and what is wrong; unknown keys are
// errors too, so a misspelt key does not silently fall back to a default.

#include <string>

#include "core/common/error.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

/// Parses and validates a scenario; covers without explicit heights are draped.
/// `source_name` prefixes every error message (normally the file path).
Expected<Scene> parseScenario(const std::string& yaml_text, const std::string& source_name);

/// Reads and parses a scenario file (kNotFound / kIo when it cannot be read).
Expected<Scene> loadScenarioFile(const std::string& path);

/// Writes a scene as scenario YAML that parseScenario reads back to an equal scene (numbers are
/// printed in their shortest exact form; orientations as URDF roll-pitch-yaw).
std::string toYaml(const Scene& scene);

/// Writes toYaml(scene) to `path`.
Expected<void> saveScenarioFile(const Scene& scene, const std::string& path);

}  // namespace rfgrasp::sim
