#pragma once
// JSON of the engine's events (core/engine/events.hpp), the `data` of the `task.<type>` events
// the API streams. Every field is written, numbers in full precision (NaN and infinities as
// null); each type's schema is `task.<type>` in openapi.yaml.

#include <nlohmann/json_fwd.hpp>

#include "core/engine/events.hpp"

namespace rfgrasp::api {

nlohmann::json toJson(const engine::Event& event);

}  // namespace rfgrasp::api
