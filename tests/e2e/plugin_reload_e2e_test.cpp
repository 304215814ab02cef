// End to end: hot reloads of the planner slot while tasks use it. The daemon loads its planner
// from a private plugin folder (a copy of test_planner_v1 under the slot's file name); a new
// build (test_planner_v2) is moved into that folder while a queue of tasks runs, and a build
// whose self-test fails is refused over the API.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "sim/scene/scenario_yaml.hpp"
#include "tests/e2e/daemon_fixture.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kBuiltPlugins = RFGRASP_PLUGIN_DIR;

class PluginReloadE2eTest : public DaemonE2eTest {
 protected:
  fs::path pluginDir() const { return dir_ / "plugins"; }
  void prepare() override {
    fs::create_directories(pluginDir());
    fs::copy_file(kBuiltPlugins / "libtest_planner_v1.so", pluginDir() / "libtest_planner.so");
    // Builds to reload by API: only files in the plugin folder are loaded.
    for (const char* f : {"libtest_planner_v1.so", "libtest_planner_bad_selftest.so"}) {
      fs::copy_file(kBuiltPlugins / f, pluginDir() / f);
    }
    fs::create_symlink(kBuiltPlugins / "libgrasp_rf_dqn.so", pluginDir() / "libgrasp_rf_dqn.so");
  }
  CellOptions cellOptions() const override {
    CellOptions o;
    o.scenario = "sort-open-table.yaml";
    o.plugin_dir = pluginDir().string();
    o.planner = "test_planner";
    o.planner_params = "{horizon: 1}";
    return o;
  }
  json plugins() const {
    auto r = daemon_->get("/v1/plugins");
    EXPECT_TRUE(r && r->status == 200);
    return r ? json::parse(r->body) : json::object();
  }
  static json slot(const json& plugins, const std::string& name) {
    for (const auto& p : plugins["plugins"]) {
      if (p["slot"] == name) return p;
    }
    return json::object();
  }
  std::string tagOf(const std::string& object) const {
    auto scene = sim::loadScenarioFile(std::string(RFGRASP_SOURCE_DIR) +
                                       "/configs/scenarios/sort-open-table.yaml");
    EXPECT_TRUE(scene);
    const sim::Object* o = scene ? scene->findObject(object) : nullptr;
    EXPECT_TRUE(o && o->tag) << object;
    return o && o->tag ? o->tag->epc_hex : "";
  }
  /// A short retrieve: the planner is taken for it; the grasp limit keeps it short.
  json retrieve(const std::string& object) const {
    return {{"kind", "retrieve"}, {"epc", tagOf(object)}, {"max_grasp_attempts", 3}};
  }
};

TEST_F(PluginReloadE2eTest, NewBuildDroppedIntoThePluginFolderSwapsWhileAQueueRuns) {
  const json before = plugins();
  ASSERT_EQ(slot(before, "planner")["version"], "1.0.0") << before.dump(2);
  ASSERT_EQ(slot(before, "planner")["name"], "test_planner");

  // A queue of tasks that take the planner (retrieves) and that do not (inventories).
  std::vector<std::string> ids;
  for (const json& req : {retrieve("block_a"), json{{"kind", "inventory"}}, retrieve("block_b"),
                          json{{"kind", "inventory"}}}) {
    ids.push_back(daemon_->submit(req));
    ASSERT_FALSE(ids.back().empty());
  }
  // While the first retrieve explores with v1, the new build appears (write, then rename in:
  // the watcher reacts to the rename).
  const json first = daemon_->waitTask(ids[0], 120, [](const json& t) {
    return finished(t) || t.value("phase", "") == "exploring";
  });
  ASSERT_EQ(first.value("state", ""), "running") << first.dump(2);
  fs::copy_file(kBuiltPlugins / "libtest_planner_v2.so", pluginDir() / ".incoming.so.part");
  fs::rename(pluginDir() / ".incoming.so.part", pluginDir() / "libtest_planner.so");

  json now;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    now = plugins();
    // The slot serves the new build a moment before its swap record is journaled.
    if (slot(now, "planner").value("version", "") == "2.0.0" && !now["swaps"].empty() &&
        now["swaps"][0].value("to_version", "") == "test_planner 2.0.0") {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(slot(now, "planner").value("version", ""), "2.0.0")
      << "the watcher did not swap in the new build within 30 s: " << now.dump(2);
  ASSERT_EQ(now["swaps"][0].value("to_version", ""), "test_planner 2.0.0")
      << "no swap record within 30 s: " << now.dump(2);
  EXPECT_EQ(slot(now, "planner")["path"], (pluginDir() / "libtest_planner.so").string());
  EXPECT_EQ(slot(now, "grasp_policy"), slot(before, "grasp_policy"));
  ASSERT_FALSE(now["swaps"].empty());
  const json& swap = now["swaps"][0];
  EXPECT_EQ(swap["slot"], "planner");
  EXPECT_TRUE(swap["ok"].get<bool>()) << swap.dump();
  EXPECT_EQ(swap["from_version"], "test_planner 1.0.0");
  EXPECT_EQ(swap["to_version"], "test_planner 2.0.0");

  // Every task of the queue ends well: the running one on the old build, the rest on the new.
  for (const auto& id : ids) {
    const json t = daemon_->waitTask(id, 240, finished);
    EXPECT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
  }
  // And an API reload back to v1 is recorded too.
  auto back =
      daemon_->post("/v1/plugins/planner/reload", json{{"path", "libtest_planner_v1.so"}}.dump());
  ASSERT_TRUE(back);
  ASSERT_EQ(back->status, 200) << back->body;
  EXPECT_EQ(json::parse(back->body)["version"], "1.0.0");
  const json end = plugins();
  EXPECT_EQ(slot(end, "planner")["version"], "1.0.0");
  EXPECT_EQ(end["swaps"][0]["from_version"], "test_planner 2.0.0");
  EXPECT_EQ(end["swaps"][0]["to_version"], "test_planner 1.0.0");
}

TEST_F(PluginReloadE2eTest, BuildFailingItsSelfTestIsRefusedAndTheOldOneServes) {
  const json before = plugins();
  auto r = daemon_->post(
      "/v1/plugins/planner/reload",
      json{{"path", (pluginDir() / "libtest_planner_bad_selftest.so").string()}}.dump());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
  EXPECT_EQ(r->headers["content-type"], "application/problem+json");
  const std::string detail = json::parse(r->body).value("detail", "");
  EXPECT_NE(detail.find("planner reload failed at self_test"), std::string::npos) << detail;
  EXPECT_NE(detail.find("canned problem gave a wrong answer"), std::string::npos) << detail;
  EXPECT_NE(detail.find("keeping test_planner 1.0.0"), std::string::npos) << detail;
  const json after = plugins();
  EXPECT_EQ(after["plugins"], before["plugins"]);
  ASSERT_FALSE(after["swaps"].empty());
  EXPECT_FALSE(after["swaps"][0]["ok"].get<bool>());
  EXPECT_EQ(after["swaps"][0]["stage"], "self_test");
  EXPECT_EQ(after["swaps"][0]["to_version"], "test_planner 9.9.9");
  // The old planner keeps serving: the next task that needs it works.
  const std::string id = daemon_->submit(retrieve("block_a"));
  ASSERT_FALSE(id.empty());
  const json t = daemon_->waitTask(id, 240, finished);
  EXPECT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
  EXPECT_EQ(plugins()["plugins"], before["plugins"]);
}

}  // namespace
}  // namespace rfgrasp::e2e
