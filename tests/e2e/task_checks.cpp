#include "tests/e2e/task_checks.hpp"

#include <algorithm>
#include <optional>

#include "sim/scene/scenario_yaml.hpp"

namespace rfgrasp::e2e {

using nlohmann::json;

std::string scenarioPath(const std::string& file) {
  return std::string(RFGRASP_SOURCE_DIR) + "/configs/scenarios/" + file;
}

sim::Scene loadScene(const std::string& file) {
  auto scene = sim::loadScenarioFile(scenarioPath(file));
  EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
  return scene ? *scene : sim::Scene{};
}

/// Whether p_W lies over the footprint of `bin` (an upright bin: yaw only) and below its rim
/// plus a margin for the item's height.
::testing::AssertionResult insideBin(const Eigen::Vector3d& p_W, const sim::Occluder& bin) {
  const Eigen::Vector3d p_O = bin.T_W_O.inverse() * p_W;
  const Eigen::Vector3d half = bin.size_m / 2;
  if (std::abs(p_O.x()) <= half.x() && std::abs(p_O.y()) <= half.y() && p_O.z() >= -0.02 &&
      p_O.z() <= bin.size_m.z() + 0.05) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "(" << p_W.transpose() << ") is not in bin '" << bin.name << "' (" << p_O.transpose()
         << " in its frame; footprint +-" << half.x() << " x +-" << half.y() << ", rim at "
         << bin.size_m.z() << ")";
}

/// Runs an inventory and returns GET /v1/tags by EPC.
std::map<std::string, json> inventory(const Daemon& d) {
  const std::string id = d.submit({{"kind", "inventory"}});
  if (id.empty()) return {};
  const json t = d.waitTask(id, 60, finished);
  EXPECT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
  auto tags = d.get("/v1/tags");
  EXPECT_TRUE(tags && tags->status == 200);
  std::map<std::string, json> out;
  if (!tags) return out;
  const json listed = json::parse(tags->body);
  for (const auto& tag : listed["tags"]) out[tag["epc"]] = tag;
  return out;
}

Eigen::Vector3d position(const json& tag) {
  return Eigen::Vector3d(tag["position"][0].get<double>(), tag["position"][1].get<double>(),
                         tag["position"][2].get<double>());
}

std::vector<std::string> phaseNames(const json& task) {
  std::vector<std::string> out;
  for (const auto& p : task["report"]["phases"]) out.push_back(p["phase"]);
  return out;
}

/// Submits `request` and waits for the task to finish, recording the events meanwhile.
TaskRun runTask(const Daemon& d, const json& request) {
  TaskRun run;
  EventRecorder recorder(d, 300);
  const std::string id = d.submit(request);
  EXPECT_FALSE(id.empty());
  if (!id.empty()) run.task = d.waitTask(id, 300, finished);
  run.events = recorder.finish();
  return run;
}

/// An event's data (the envelope's "data"); an empty object where it has none.
json eventData(const client::Event& e) {
  const json envelope = json::parse(e.data, nullptr, /*allow_exceptions=*/false);
  return envelope.is_object() ? envelope.value("data", json::object()) : json::object();
}

void expectRetrieveIntoTheBin(const Daemon& d) {
  const sim::Scene scene = loadScene("open-block.yaml");
  ASSERT_EQ(scene.place_bins.size(), 1u);
  const auto [t, events] = runTask(d, {{"kind", "retrieve"}, {"epc", kTargetEpc}});
  ASSERT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
  // Each decision looks straight down on the target; after a grasp that lifted something the
  // scene changed, and the next decision looks from the same view (the tag's estimate moves by
  // millimetres), not from one turned about the target.
  std::vector<Eigen::Vector3d> views;
  for (const auto& e : events) {
    if (e.type != "task.grasp_view") continue;
    const json data = eventData(e);
    views.emplace_back(data["camera_p_W"][0], data["camera_p_W"][1], data["camera_p_W"][2]);
  }
  ASSERT_GE(views.size(), 2u);
  for (std::size_t i = 1; i < views.size(); ++i) {
    EXPECT_LT((views[i] - views[i - 1]).norm(), 0.02) << "views " << i - 1 << " and " << i;
  }
  // The red block off the target went down on a free spot near where it was lifted, at least
  // 25 cm from the target (the config's `set_aside: nearest`), not in the corner the cell keeps
  // clear, 0.59 m from it.
  int set_aside = 0;
  for (const auto& e : events) {
    if (e.type != "task.set_aside") continue;
    ++set_aside;
    const json data = eventData(e);
    const Eigen::Vector2d p(data["p_W"][0], data["p_W"][1]);
    EXPECT_GE((p - Eigen::Vector2d(0.66, 0.0)).norm(), 0.25) << e.data;
    EXPECT_LT((p - Eigen::Vector2d(0.64, 0.015)).norm(), 0.35) << e.data;
  }
  EXPECT_GE(set_aside, 1);
  const json& r = t["report"];
  EXPECT_GE(r["grasp_attempts"].get<int>(), 1);
  EXPECT_LE(r["grasp_attempts"].get<int>(), 10);  // the default limit
  EXPECT_GE(r["grasp_successes"].get<int>(), 1);
  EXPECT_GT(r["traveled_m"].get<double>(), 0.0);
  EXPECT_GT(r["traveled_until_grasp_m"].get<double>(), 0.0);
  EXPECT_LE(r["traveled_until_grasp_m"].get<double>(), r["traveled_m"].get<double>());
  // Where the way to the grasp went: every motion counted once, in one part.
  const json& parts = r["until_grasp"];
  double sum = 0.0;
  for (const auto& [name, m] : parts.items()) sum += m.get<double>();
  EXPECT_NEAR(sum, r["traveled_until_grasp_m"].get<double>(), 1e-6) << r.dump(2);
  EXPECT_GT(parts["grasping_m"].get<double>(), 0.0) << r.dump(2);
  // The scenario's initial pose looks down at the table: exploration starts there, not home.
  // The block off the target first, then the target: after the first attempt the arm goes
  // back to the view that attempt was decided from, not home either (home and back again
  // would add about 0.8 m).
  EXPECT_GE(r["grasp_attempts"].get<int>(), 2) << r.dump(2);
  EXPECT_EQ(parts["home_m"].get<double>(), 0.0) << r.dump(2);
  // A retrieval ends with its target: all its exploring came before the grasp.
  EXPECT_NEAR(parts["exploring_m"].get<double>(), r["exploration_m"].get<double>(), 1e-6);
  EXPECT_EQ(parts.size(), 6u) << r.dump(2);
  ASSERT_EQ(r["items"].size(), 1u) << r.dump(2);
  EXPECT_EQ(r["items"][0]["epc"], kTargetEpc);
  EXPECT_TRUE(r["items"][0]["placed"].get<bool>());
  // The phases in the order a retrieval goes through them, each with a time span.
  const std::vector<std::string> phases = phaseNames(t);
  ASSERT_FALSE(phases.empty());
  EXPECT_EQ(phases.front(), "localizing");
  std::size_t next = 0;
  for (const char* wanted : {"exploring", "grasping", "verifying", "placing"}) {
    const auto it = std::find(phases.begin() + static_cast<long>(next), phases.end(), wanted);
    ASSERT_NE(it, phases.end()) << "no " << wanted << " phase after #" << next << ": "
                                << r["phases"].dump();
    next = static_cast<std::size_t>(it - phases.begin()) + 1;
  }
  for (const auto& p : r["phases"])
    EXPECT_LE(p["start_s"].get<double>(), p["end_s"].get<double>()) << p;
  // Where the reader now finds the tag: in the scenario's place bin.
  const auto tags = inventory(d);
  ASSERT_TRUE(tags.contains(kTargetEpc)) << "the target's tag is no longer read; the reader sees "
                                         << json(tags).dump(2) << "\nretrieve: " << t.dump(2);
  EXPECT_TRUE(insideBin(position(tags.at(kTargetEpc)), scene.place_bins[0]));
  // ... where the task itself located it after the drop, before it said it placed it.
  std::optional<Eigen::Vector3d> after_drop;
  bool dropped = false;
  for (const auto& e : events) {
    EXPECT_NE(e.type, "task.place_missed") << e.data;
    if (e.type == "task.grasp_success") dropped = true;
    if (dropped && e.type == "task.tag_located" && !after_drop) {
      const json data = eventData(e);
      after_drop = Eigen::Vector3d(data["p_W"][0], data["p_W"][1], data["p_W"][2]);
    }
  }
  ASSERT_TRUE(after_drop.has_value()) << "no tag_located after the grasp that held the target";
  EXPECT_TRUE(insideBin(*after_drop, scene.place_bins[0])) << after_drop->transpose();
  auto cell = json::parse(d.get("/v1/cell")->body);
  EXPECT_EQ(cell["mode"], "idle") << cell.dump();
}

}  // namespace rfgrasp::e2e
