// Every event the engine reports has its schema in openapi.yaml (task.<type>), and what the
// codec writes for it is what that schema says: the same fields, all required, of its types.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>

#include "api/event_codecs.hpp"
#include "api/openapi_text.hpp"

namespace rfgrasp::api {
namespace {

using nlohmann::json;

YAML::Node schemas() { return YAML::Load(std::string(kOpenApiYaml))["components"]["schemas"]; }

// Whether `value` is what the property's schema allows (the kinds openapi.yaml uses here).
::testing::AssertionResult fits(const YAML::Node& property, const json& value) {
  if (property["$ref"]) {
    const auto ref = property["$ref"].as<std::string>();
    if (ref != "#/components/schemas/Point_W") {
      return ::testing::AssertionFailure() << "unexpected $ref " << ref;
    }
    if (!value.is_array() || value.size() != 3) {
      return ::testing::AssertionFailure() << value.dump() << " is not a point";
    }
    for (const auto& v : value) {
      if (!v.is_number())
        return ::testing::AssertionFailure() << value.dump() << " has a non-number";
    }
    return ::testing::AssertionSuccess();
  }
  const auto type = property["type"].as<std::string>();
  if (value.is_null() && property["nullable"] && property["nullable"].as<bool>()) {
    return ::testing::AssertionSuccess();
  }
  if (type == "array") {
    if (!value.is_array()) return ::testing::AssertionFailure() << value.dump() << " is no array";
    const auto n = value.size();
    if ((property["minItems"] && n < property["minItems"].as<std::size_t>()) ||
        (property["maxItems"] && n > property["maxItems"].as<std::size_t>())) {
      return ::testing::AssertionFailure() << value.dump() << " has the wrong length";
    }
    for (const auto& item : value) {
      if (auto ok = fits(property["items"], item); !ok) return ok;
    }
    return ::testing::AssertionSuccess();
  }
  if (type == "object") {
    if (!value.is_object()) return ::testing::AssertionFailure() << value.dump() << " is no object";
    std::set<std::string> required, written;
    for (const auto& r : property["required"]) required.insert(r.as<std::string>());
    for (const auto& [key, v] : value.items()) {
      written.insert(key);
      if (!property["properties"][key]) {
        return ::testing::AssertionFailure() << "field " << key << " is not in the schema";
      }
      if (auto ok = fits(property["properties"][key], v); !ok) return ok;
    }
    if (written != required) {
      return ::testing::AssertionFailure() << value.dump() << " lacks a required field";
    }
    return ::testing::AssertionSuccess();
  }
  const bool ok =
      (type == "integer" && value.is_number_integer()) || (type == "number" && value.is_number()) ||
      (type == "string" && value.is_string()) || (type == "boolean" && value.is_boolean());
  if (!ok) return ::testing::AssertionFailure() << value.dump() << " is not of type " << type;
  if (property["enum"] && value.is_string()) {
    for (const auto& option : property["enum"]) {
      if (option.as<std::string>() == value.get<std::string>()) {
        return ::testing::AssertionSuccess();
      }
    }
    return ::testing::AssertionFailure() << value.dump() << " is not in the schema's enum";
  }
  return ::testing::AssertionSuccess();
}

// A default event of each alternative, with the enumerated strings set to allowed values.
template <typename T>
engine::Event sample() {
  T e{};
  if constexpr (std::is_same_v<T, engine::events::PlannerStep>) {
    e.outcome = "terminated";
    e.termination = "tag_visible";
    e.regions = {{geometry::Vec3(0.6, 0.0, 0.05), geometry::Mat3::Identity() * 1e-4, true}};
    e.camera_path_W = {geometry::Vec3(0.5, 0.1, 0.5), geometry::Vec3(0.55, 0.05, 0.45)};
  }
  return e;
}

template <std::size_t... I>
std::vector<engine::Event> allEvents(std::index_sequence<I...>) {
  return {sample<std::variant_alternative_t<I, engine::Event>>()...};
}

std::vector<engine::Event> allEvents() {
  return allEvents(std::make_index_sequence<std::variant_size_v<engine::Event>>());
}

TEST(EventSchemaTest, EveryEventTypeHasASchemaThatItsJsonFits) {
  const YAML::Node all = schemas();
  for (const engine::Event& event : allEvents()) {
    const std::string name = std::string("task.") + engine::eventType(event);
    SCOPED_TRACE(name);
    const YAML::Node schema = all[name];
    ASSERT_TRUE(schema) << "openapi.yaml has no schema " << name;
    const json j = toJson(event);
    ASSERT_TRUE(j.is_object());
    std::set<std::string> required, properties, written;
    for (const auto& r : schema["required"]) required.insert(r.as<std::string>());
    for (const auto& p : schema["properties"]) properties.insert(p.first.as<std::string>());
    for (const auto& [key, value] : j.items()) {
      written.insert(key);
      ASSERT_TRUE(schema["properties"][key]) << "field " << key << " is not in the schema";
      EXPECT_TRUE(fits(schema["properties"][key], value)) << key;
    }
    EXPECT_EQ(written, properties);
    EXPECT_EQ(written, required);
  }
}

// The schemas an anyOf of the contract lists (EngineEventData, LifecycleEventData).
std::set<std::string> listedIn(const std::string& family) {
  std::set<std::string> listed;
  for (const auto& ref : schemas()[family]["anyOf"]) {
    const auto target = ref["$ref"].as<std::string>();
    listed.insert(target.substr(target.rfind('/') + 1));
  }
  return listed;
}

TEST(EventSchemaTest, EveryTaskEventSchemaIsAnEventTheEngineReports) {
  std::set<std::string> types;
  for (const engine::Event& event : allEvents()) types.insert(engine::eventType(event));
  EXPECT_EQ(types.size(), std::variant_size_v<engine::Event>) << "two events share a type name";
  const std::set<std::string> lifecycle = listedIn("LifecycleEventData");
  for (const auto& entry : schemas()) {
    const auto name = entry.first.as<std::string>();
    if (!name.starts_with("task.") || lifecycle.contains(name)) continue;
    EXPECT_TRUE(types.contains(name.substr(5))) << name << " describes no engine event";
  }
}

// The event envelope's data names every task event's schema, the engine's and the task's
// lifecycle's (each in one of the two), so that a client generated from the contract knows
// each of them.
TEST(EventSchemaTest, TheEnvelopeListsEveryTaskEventSchema) {
  std::set<std::string> listed = listedIn("EngineEventData");
  for (const std::string& name : listedIn("LifecycleEventData")) {
    EXPECT_TRUE(listed.insert(name).second) << name << " is listed as both kinds";
  }
  std::set<std::string> defined;
  for (const auto& entry : schemas()) {
    const auto name = entry.first.as<std::string>();
    if (name.starts_with("task.")) defined.insert(name);
  }
  EXPECT_EQ(listed, defined);
}

// A key twice in one mapping: YAML readers keep one of the two (which one depends on the
// reader), so half of what was written is lost to some clients.
void expectNoKeyTwice(const YAML::Node& node, const std::string& path) {
  if (node.IsMap()) {
    std::set<std::string> keys;
    for (const auto& entry : node) {
      const auto key = entry.first.as<std::string>();
      EXPECT_TRUE(keys.insert(key).second) << path << ": key '" << key << "' appears twice";
      expectNoKeyTwice(entry.second, path + "/" + key);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      expectNoKeyTwice(node[i], path + "[" + std::to_string(i) + "]");
    }
  }
}

TEST(OpenApiTest, NoMappingHasAKeyTwice) {
  expectNoKeyTwice(YAML::Load(std::string(kOpenApiYaml)), "openapi.yaml");
}

TEST(EventSchemaTest, NumbersThatAreNotFiniteAreWrittenAsNull) {
  engine::events::PlannerStep step;
  step.cost = std::numeric_limits<double>::infinity();
  step.solve_s = std::nan("");
  // What the wire gets: parsed back, valid JSON with nulls where the numbers were not finite.
  const json back = json::parse(toJson(engine::Event(step)).dump());
  EXPECT_TRUE(back["cost"].is_null());
  EXPECT_TRUE(back["solve_s"].is_null());
  EXPECT_EQ(back["step"], 0);
}

TEST(EventSchemaTest, StringsAreEscapedWhateverTheyHold) {
  const engine::Event e = engine::events::GraspFailed{2, "tab\there \"quoted\"\nnew line \x01"};
  const json back = json::parse(toJson(e).dump());
  EXPECT_EQ(back["why"], "tab\there \"quoted\"\nnew line \x01");
  EXPECT_EQ(back["attempt"], 2);
}

}  // namespace
}  // namespace rfgrasp::api
