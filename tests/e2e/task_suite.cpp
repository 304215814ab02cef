#include "tests/e2e/task_suite.hpp"

#include <chrono>
#include <set>
#include <thread>

#include "tests/e2e/task_checks.hpp"

namespace rfgrasp::e2e {

using nlohmann::json;

void useGraspPolicy(const Daemon& d, const std::string& library) {
  auto r = d.post("/v1/plugins/grasp_policy/reload",
                  json{{"path", std::string(RFGRASP_PLUGIN_DIR) + "/" + library}}.dump());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
}

TaskRun retrieveWithPolicy(const Daemon& d, const std::string& library, int max_attempts,
                           const std::string& epc) {
  useGraspPolicy(d, library);
  if (::testing::Test::HasFatalFailure()) return {};
  return runTask(d, {{"kind", "retrieve"}, {"epc", epc}, {"max_grasp_attempts", max_attempts}});
}

void expectIdleWithoutFault(const Daemon& d) {
  auto cell = d.get("/v1/cell");
  ASSERT_TRUE(cell);
  const json c = json::parse(cell->body);
  EXPECT_EQ(c["mode"], "idle") << cell->body;
  EXPECT_FALSE(c.contains("fault")) << cell->body;
}

bool inMotion(const json& t) {
  const std::string phase = t.value("phase", "");
  return finished(t) || (t.value("state", "") == "running" &&
                         (phase == "exploring" || phase == "grasping" || phase == "placing"));
}

void expectArmStill(const Daemon& d, const json& cell, const std::string& after) {
  ASSERT_EQ(cell["q_rad"].size(), 6u) << cell.dump();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // time for a drift to show
  const json later = json::parse(d.get("/v1/cell")->body);
  ASSERT_EQ(later["q_rad"].size(), 6u) << later.dump();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(cell["q_rad"][i].get<double>(), later["q_rad"][i].get<double>(), 1e-6)
        << "joint " << i << " still moves after " << after;
  }
}

void expectInventoryOfOpenBlock(const Daemon& d) {
  auto created = d.post("/v1/tasks", R"({"kind": "inventory"})");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const std::string id = json::parse(created->body)["id"];
  const json t = d.waitTask(id, 120, finished);
  ASSERT_EQ(t["state"], "succeeded") << t.dump(2);
  auto tags = d.get("/v1/tags");
  ASSERT_TRUE(tags);
  ASSERT_EQ(tags->status, 200);
  // open-block.yaml: the target's tag at (0.66, 0, 0.0501), the can's at (0.75, -0.1, 0.1001).
  std::map<std::string, Eigen::Vector3d> truth = {{kTargetEpc, {0.66, 0.0, 0.0501}},
                                                  {kCanEpc, {0.75, -0.1, 0.1001}}};
  int found = 0;
  const json listed = json::parse(tags->body);
  for (const auto& tag : listed["tags"]) {
    auto it = truth.find(tag["epc"].get<std::string>());
    if (it == truth.end()) continue;
    const Eigen::Vector3d p(tag["position"][0], tag["position"][1], tag["position"][2]);
    EXPECT_LT((p - it->second).norm(), 0.03) << tag.dump();
    ++found;
  }
  EXPECT_EQ(found, 2);
}

void expectSortOfTheGreenBlocks(const Daemon& d) {
  const sim::Scene scene = loadScene("sort-open-table.yaml");
  ASSERT_EQ(scene.place_bins.size(), 1u);
  const sim::Object* a = scene.findObject("block_a");
  const sim::Object* b = scene.findObject("block_b");
  const sim::Object* can = scene.findObject("blue_can");
  ASSERT_TRUE(a && b && can && a->tag && b->tag && can->tag);
  const std::set<std::string> of_class = {a->tag->epc_hex, b->tag->epc_hex};
  // The catalog classifies them.
  auto before = inventory(d);
  for (const auto& epc : of_class) {
    ASSERT_TRUE(before.contains(epc)) << epc;
    EXPECT_EQ(before[epc]["class"], "green_block");
  }
  ASSERT_TRUE(before.contains(can->tag->epc_hex));
  EXPECT_EQ(before[can->tag->epc_hex]["class"], "blue_can");
  const Eigen::Vector3d can_before = position(before[can->tag->epc_hex]);

  const std::string id = d.submit({{"kind", "sort"}, {"class", "green_block"}});
  ASSERT_FALSE(id.empty());
  const json t = d.waitTask(id, 400, finished);
  ASSERT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
  std::set<std::string> placed;
  for (const auto& item : t["report"]["items"]) {
    EXPECT_TRUE(of_class.contains(item["epc"])) << "sorted an item of another class: " << item;
    EXPECT_TRUE(item["placed"].get<bool>()) << item;
    if (item["placed"].get<bool>()) placed.insert(item["epc"]);
  }
  EXPECT_EQ(placed, of_class) << t["report"]["items"].dump();

  auto after = inventory(d);
  for (const auto& epc : of_class) {
    ASSERT_TRUE(after.contains(epc)) << epc;
    EXPECT_TRUE(insideBin(position(after[epc]), scene.place_bins[0])) << epc;
  }
  ASSERT_TRUE(after.contains(can->tag->epc_hex));
  const Eigen::Vector3d can_after = position(after[can->tag->epc_hex]);
  const Eigen::Vector3d can_truth = can->T_W_O * can->tag->p_O;
  EXPECT_LT((can_after - can_truth).norm(), 0.03) << "the can moved: " << can_after.transpose();
  EXPECT_LT((can_after - can_before).norm(), 0.03)
      << can_before.transpose() << " -> " << can_after.transpose();
}

void expectCancelStopsTheArm(const Daemon& d) {
  const std::string id = d.submit({{"kind", "retrieve"}, {"epc", kTargetEpc}});
  ASSERT_FALSE(id.empty());
  const json moving = d.waitTask(id, 120, inMotion);
  ASSERT_EQ(moving.value("state", ""), "running")
      << "the retrieve never reached a motion phase: " << moving.dump(2);
  auto c = d.post("/v1/tasks/" + id + "/cancel");
  ASSERT_TRUE(c);
  ASSERT_EQ(c->status, 200) << c->body;
  const json answer = json::parse(c->body);
  // The defined answer for a running task: the task, still running, with the request noted.
  EXPECT_EQ(answer["id"], id);
  EXPECT_EQ(answer["state"], "running") << answer.dump(2);
  EXPECT_TRUE(answer["cancel_requested"].get<bool>()) << answer.dump(2);
  const json t = d.waitTask(id, 30, finished);
  ASSERT_EQ(t.value("state", ""), "canceled") << "the task did not stop within 30 s: " << t.dump(2);
  EXPECT_TRUE(t["cancel_requested"].get<bool>());
  EXPECT_NE(t.value("failure_reason", "").find("cancel"), std::string::npos) << t.dump(2);
  // The cell: idle, no task, and the arm holds still.
  const json a = json::parse(d.get("/v1/cell")->body);
  EXPECT_EQ(a["mode"], "idle") << a.dump();
  EXPECT_FALSE(a.contains("running_task") && !a["running_task"].get<std::string>().empty())
      << a.dump();
  expectArmStill(d, a, "the cancel");
  // The cell takes the next task.
  const std::string next = d.submit({{"kind", "inventory"}});
  ASSERT_FALSE(next.empty());
  EXPECT_EQ(d.waitTask(next, 60, finished).value("state", ""), "succeeded");
}

void expectAProtectiveStopBackedOutOf(const Daemon& d) {
  // A policy whose grasp lies below the place bin's rim: the approach's straight descent puts
  // the fingertips onto the rim and the arm stops. The engine resets the stop, backs the arm
  // out the way it came, reports the contact and counts a failed attempt; the policy, shown
  // that, refuses, and the task ends at the limit with the cell idle, not in a fault.
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(run = retrieveWithPolicy(d, "libtest_grasp_below_rim.so", 2));
  const json& t = run.task;
  const std::vector<client::Event>& events = run.events;
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  const std::string why = t.value("failure_reason", "");
  EXPECT_NE(why.find("grasp limit reached: 2 attempts"), std::string::npos) << why;
  EXPECT_NE(why.find("the grasp policy last said: test: shown 1 failed grasps"), std::string::npos)
      << why;
  EXPECT_EQ(t["report"]["grasp_attempts"].get<int>(), 1) << t.dump(2);
  int contacts = 0, backed_out = 0;
  std::string seen;
  for (const auto& e : events) {
    if (e.type == "cell.fault") ADD_FAILURE() << "a cell fault: " << e.data;
    if (e.type == "task.contact") {
      ++contacts;
      const json data = eventData(e);
      EXPECT_NE(data.value("fault", "").find("place_bin"), std::string::npos) << e.data;
      EXPECT_EQ(data.value("recoveries_left", -1), 1) << e.data;
      // Stopped over the rim, above the grasp.
      ASSERT_TRUE(data.contains("tcp_p_W")) << e.data;
      EXPECT_NEAR(data["tcp_p_W"][0].get<double>(), 0.497, 0.03) << e.data;
      EXPECT_GT(data["tcp_p_W"][2].get<double>(), 0.13) << e.data;
    }
    if (e.type == "task.grasp_failed") {
      seen += e.data + "\n";
      if (e.data.find("the arm met something during the approach to the grasp and backed out") !=
          std::string::npos) {
        ++backed_out;
      }
    }
  }
  EXPECT_EQ(contacts, 1);
  EXPECT_EQ(backed_out, 1) << seen;
  // Backed out: nothing presses on the rim, and the cell takes the next task without a reset.
  expectIdleWithoutFault(d);
}

}  // namespace rfgrasp::e2e
