// End to end: whole tasks on the simulated cell over HTTP: a retrieve into the bin, a sort of a
// class, and a cancel while the arm moves. The scenarios and seeds are fixed, so the runs are
// deterministic; the ground truth (bins, tags) is read from the scenario files.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "core/geometry/top_down.hpp"
#include "sim/scene/scenario_yaml.hpp"
#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/task_checks.hpp"
#include "tests/e2e/task_suite.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

TEST_F(DaemonE2eTest, RetrievePutsTheTargetIntoTheBin) { expectRetrieveIntoTheBin(*daemon_); }

/// A planner whose waypoints turn the base joint 0.02 rad each, five to a plan, for three
/// plans; then it says the tag is in view. The grasp policy refuses.
class RecedingHorizonE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.planner = "test_planner_v1";
    o.planner_params = "{horizon: 5, step_rad: 0.02, steps: 3}";
    o.grasp_policy = "test_grasp_refuser";
    return o;
  }
};

TEST_F(RecedingHorizonE2eTest, OnlyEachPlansFirstWaypointIsExecutedBeforeTheNextPlan) {
  const auto [t, events] =
      runTask(*daemon_, {{"kind", "retrieve"}, {"epc", kTargetEpc}, {"max_grasp_attempts", 1}});
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  int steps = 0, terminated = 0;
  for (const auto& e : events) {
    if (e.type != "task.planner_step") continue;
    const std::string outcome = eventData(e).value("outcome", "");
    steps += outcome == "step";
    terminated += outcome == "terminated";
  }
  EXPECT_EQ(steps, 3);
  EXPECT_EQ(terminated, 1);
  // Three first waypoints: the base turns 0.06 rad, and the tcp, 0.25 to 1 m from the base's
  // axis, travels 1.5 to 6 cm. Whole plans would turn it 0.3 rad (7.5 to 30 cm).
  const double explored = t["report"]["exploration_m"].get<double>();
  EXPECT_GT(explored, 0.015) << t.dump(2);
  EXPECT_LT(explored, 0.06) << t.dump(2);
}

TEST_F(DaemonE2eTest, CancelWhileTheArmMovesStopsItAndFreesTheCell) {
  expectCancelStopsTheArm(*daemon_);
}

// Sort: the cell classifies tags by the catalog; every item of the class goes to the bin and
// the item of the other class stays where it was.
class SortE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.scenario = "sort-open-table.yaml";
    o.catalog = scenarioPath("sort-open-table.catalog.yaml");
    return o;
  }
};

TEST_F(SortE2eTest, SortPlacesEveryItemOfTheClassAndLeavesTheOthers) {
  expectSortOfTheGreenBlocks(*daemon_);
}

TEST_F(DaemonE2eTest, GraspPolicyRefusalsCountAsAttemptsAndTheTaskSaysWhy) {
  // A grasp policy that never finds a safe grasp: each refusal is an attempt, the task explores
  // again after it, and the task fails at the limit with the policy's last word.
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(run = retrieveWithPolicy(*daemon_, "libtest_grasp_refuser.so", 3));
  const json& t = run.task;
  const std::vector<client::Event>& events = run.events;
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  const std::string why = t.value("failure_reason", "");
  EXPECT_NE(why.find("grasp limit reached: 3 attempts"), std::string::npos) << why;
  EXPECT_NE(why.find("the grasp policy last said: test refusal"), std::string::npos) << why;
  EXPECT_EQ(t["report"]["grasp_attempts"].get<int>(), 0) << "nothing was executed";
  int refused = 0;
  std::optional<Eigen::Vector3d> tag;
  std::vector<double> view_yaws;
  for (const auto& e : events) {
    const json data = eventData(e);
    if (e.type == "task.tag_located") {
      tag = Eigen::Vector3d(data["p_W"][0], data["p_W"][1], data["p_W"][2]);
    }
    if (e.type == "task.grasp_view") {
      // Each decision is made looking straight down from the training height: on the tag
      // first, then (after a refusal) 8 cm off it, past another side of what surrounds it.
      ASSERT_TRUE(tag) << "a grasp view before the tag was located";
      const Eigen::Vector3d c(data["camera_p_W"][0], data["camera_p_W"][1], data["camera_p_W"][2]);
      const double off = (c - *tag).head<2>().norm();
      if (view_yaws.empty()) {
        EXPECT_LT(off, 0.02) << e.data << " tag " << tag->transpose();
      } else {
        EXPECT_NEAR(off, 0.08, 0.025) << e.data << " tag " << tag->transpose();
      }
      EXPECT_NEAR(c.z(), 0.6, 0.06) << e.data;
      view_yaws.push_back(data["tcp_yaw_rad"].get<double>());
    }
    if (e.type != "task.grasp_refused") continue;
    ++refused;
    EXPECT_NE(e.data.find("test refusal (the request carried 0 failed grasps)"), std::string::npos)
        << e.data;
  }
  // Two refusals go back to exploring; the third reaches the limit and ends the task.
  EXPECT_EQ(refused, 3);
  // One view per decision, each turned about the tag from the last.
  ASSERT_EQ(view_yaws.size(), 3u);
  for (std::size_t i = 1; i < view_yaws.size(); ++i) {
    const double turn = std::abs(std::remainder(view_yaws[i] - view_yaws[i - 1], 2 * M_PI));
    EXPECT_GT(turn, M_PI / 4) << "views " << i - 1 << " and " << i << " at the same yaw";
  }
}

TEST_F(DaemonE2eTest, AGraspFarFromTheViewIsLookedAtFromAboveAndDecidedAgain) {
  // A policy whose first grasp lies 20 cm beside the tag, and which refuses after: the engine
  // does not make that grasp, but looks straight down on its site and asks again, and the
  // second answer (the refusal) is the one that counts.
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(run = retrieveWithPolicy(*daemon_, "libtest_grasp_far.so", 1));
  const json& t = run.task;
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  const std::string why = t.value("failure_reason", "");
  EXPECT_NE(why.find("the grasp policy last said: test: decision 2 refused"), std::string::npos)
      << why;
  EXPECT_EQ(t["report"]["grasp_attempts"].get<int>(), 0) << "nothing was executed";
  std::optional<Eigen::Vector3d> tag;
  int site_views = 0;
  for (const auto& e : run.events) {
    const json data = eventData(e);
    if (e.type == "task.grasp_attempt") ADD_FAILURE() << "a grasp was made: " << e.data;
    if (e.type == "task.tag_located" && !tag) {
      tag = Eigen::Vector3d(data["p_W"][0], data["p_W"][1], data["p_W"][2]);
    }
    if (e.type != "task.grasp_site_view") continue;
    ++site_views;
    ASSERT_TRUE(tag);
    const Eigen::Vector3d site(data["site_p_W"][0], data["site_p_W"][1], data["site_p_W"][2]);
    const Eigen::Vector3d camera(data["camera_p_W"][0], data["camera_p_W"][1],
                                 data["camera_p_W"][2]);
    EXPECT_LT((site - *tag - Eigen::Vector3d(0, 0.2, 0)).head<2>().norm(), 1e-3) << e.data;
    EXPECT_NEAR(data["off_m"].get<double>(), 0.2, 0.03) << e.data;
    EXPECT_LT((camera - site).head<2>().norm(), 0.02) << e.data;  // straight above the site
    EXPECT_NEAR(camera.z(), 0.6, 0.06) << e.data;
  }
  EXPECT_EQ(site_views, 1);
  expectIdleWithoutFault(*daemon_);
}

TEST_F(DaemonE2eTest, AGraspOnSomethingFixedIsLetGoAndReportedImmovable) {
  // A policy that grasps the place bin's wall: the lift cannot raise it. The engine lets go,
  // backs out and counts a failed attempt (no cell fault, the cell stays usable), and shows the
  // policy that grasp as immovable; the policy then refuses, which ends the task at the limit.
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(run = retrieveWithPolicy(*daemon_, "libtest_grasp_bin_wall.so", 2));
  const json& t = run.task;
  const std::vector<client::Event>& events = run.events;
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  const std::string why = t.value("failure_reason", "");
  EXPECT_NE(why.find("grasp limit reached: 2 attempts"), std::string::npos) << why;
  EXPECT_NE(why.find("the grasp policy last said: test: shown 1 immovable grasps of 1"),
            std::string::npos)
      << why;
  EXPECT_EQ(t["report"]["grasp_attempts"].get<int>(), 1) << t.dump(2);
  int resisted = 0;
  std::string failures;
  for (const auto& e : events) {
    if (e.type == "cell.fault") ADD_FAILURE() << "a cell fault: " << e.data;
    if (e.type != "task.grasp_failed") continue;
    failures += e.data + "\n";
    if (e.data.find("the lift met resistance") != std::string::npos) ++resisted;
  }
  EXPECT_EQ(resisted, 1) << failures;
  // The cell is idle, not in a fault: no reset is needed before the next task.
  expectIdleWithoutFault(*daemon_);
}

TEST_F(DaemonE2eTest, AGraspLeaningBeyondWhatTheEngineExecutesFailsTheTaskAndSaysSo) {
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(run = retrieveWithPolicy(*daemon_, "libtest_grasp_overlean.so", 3));
  const json& t = run.task;
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  EXPECT_NE(t.value("failure_reason", "")
                .find("its grasp leans 0.692 rad from the vertical (tilt_rad 0.5, pitch_rad "
                      "0.5); the engine executes leans of at most 0.6 rad"),
            std::string::npos)
      << t.dump(2);
  EXPECT_EQ(t["report"]["grasp_attempts"].get<int>(), 0) << "nothing was executed";
  expectIdleWithoutFault(*daemon_);
}

// The in-box scenario: the target in an open cardboard box.
constexpr char kInBoxScene[] = "in-box.yaml";
using InBoxE2eTest = ScenarioE2eTest<kInBoxScene>;

/// A task whose scripted policy lifts a box by its wall with the target in it (the box-wall
/// test policies): the box came up once and was put back as lifted with the target, never
/// taken for the target held nor set aside, and the policy, shown that grasp as not to be
/// repeated, refused.
void expectTheBoxPutBackOnce(const TaskRun& run, const std::string& target) {
  const json& t = run.task;
  ASSERT_EQ(t.value("state", ""), "failed") << t.dump(2);
  EXPECT_NE(t.value("failure_reason", "").find("test: shown 1 immovable grasps of 1"),
            std::string::npos)
      << t.dump(2);
  EXPECT_EQ(t["report"]["grasps_lifted"].get<int>(), 1) << t.dump(2);
  EXPECT_EQ(t["report"]["grasp_successes"].get<int>(), 0) << t.dump(2);
  int along = 0;
  for (const auto& e : run.events) {
    if (e.type == "cell.fault") ADD_FAILURE() << "a cell fault: " << e.data;
    if (e.type == "task.set_aside" || e.type == "task.grasp_success") {
      ADD_FAILURE() << e.type << ": " << e.data;
    }
    if (e.type == "task.lifted_with_other") {
      ++along;
      EXPECT_EQ(eventData(e).value("epc", ""), target) << e.data;
    }
  }
  EXPECT_EQ(along, 1);
}

TEST_F(InBoxE2eTest, WhatRisesWithTheTargetInItIsPutBackNotSetAside) {
  // A policy that grasps the wall of the box the target lies in: the box comes up, and the
  // target's tag rises with the gripper though not between the fingers. The engine puts the
  // box back where it was (setting it aside would carry the target off with it), shows the
  // policy that grasp as not to be repeated, and the policy then refuses.
  const std::string target = "3034257BF400B7800000002C";  // in-box.yaml's target
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(run =
                              retrieveWithPolicy(*daemon_, "libtest_grasp_box_wall.so", 2, target));
  ASSERT_NO_FATAL_FAILURE(expectTheBoxPutBackOnce(run, target));
  std::vector<Eigen::Vector3d> located;
  for (const auto& e : run.events) {
    if (e.type != "task.tag_located") continue;
    const json data = eventData(e);
    located.emplace_back(data["p_W"][0], data["p_W"][1], data["p_W"][2]);
  }
  // Located before the grasp and again after the box was put back: where it was.
  ASSERT_GE(located.size(), 2u);
  EXPECT_LT((located.back() - located.front()).norm(), 0.03)
      << located.front().transpose() << " -> " << located.back().transpose();
  expectIdleWithoutFault(*daemon_);
}

// The in-low-box scenario: a tall target beside the near wall of a low open box.
constexpr char kInLowBoxScene[] = "in-low-box.yaml";
using InLowBoxE2eTest = ScenarioE2eTest<kInLowBoxScene>;

TEST_F(InLowBoxE2eTest, ATagAsNearTheFingersAsAHeldOnesButAWallBetweenThemIsNotHeld) {
  // A policy that grasps the wall of the low box beside the target: the box comes up, and the
  // target's tag rises with the gripper within the volume where a held item's tag lies. The
  // fingers hold 6 mm of cardboard, narrower than any item: the target is not taken for held
  // (and carried off in its box), the box is put back, and the policy, shown that grasp as not
  // to be repeated, refuses.
  const std::string target = "3034257BF400B7800000002F";  // in-low-box.yaml's target
  TaskRun run;
  ASSERT_NO_FATAL_FAILURE(
      run = retrieveWithPolicy(*daemon_, "libtest_grasp_low_box_wall.so", 2, target));
  ASSERT_NO_FATAL_FAILURE(expectTheBoxPutBackOnce(run, target));
  expectIdleWithoutFault(*daemon_);
}

// The beside-wall scenario: a slim target 1 cm from a fixed wall 20 cm tall.
constexpr char kBesideWallScene[] = "beside-wall.yaml";
using BesideWallE2eTest = ScenarioE2eTest<kBesideWallScene>;

TEST_F(BesideWallE2eTest, TheGripperLeansAwayFromAWallBesideTheTarget) {
  // Straight down, the gripper's body meets the wall at every turn of the wrist (the policy's
  // clearance check; gripper_clearance_test shows it on the same geometry): the target is
  // grasped leaning away from the wall, and goes into the bin.
  const std::string target = "3034257BF400B7800000002E";  // beside-wall.yaml's target
  const sim::Scene scene = loadScene(kBesideWallScene);
  ASSERT_EQ(scene.place_bins.size(), 1u);
  const auto [t, events] = runTask(*daemon_, {{"kind", "retrieve"}, {"epc", target}});
  ASSERT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
  std::map<int, json> attempts;
  int success = 0;
  for (const auto& e : events) {
    const json data = eventData(e);
    if (e.type == "cell.fault") ADD_FAILURE() << "a cell fault: " << e.data;
    if (e.type == "task.grasp_attempt") attempts[data["attempt"].get<int>()] = data;
    if (e.type == "task.grasp_success") success = data["attempt"].get<int>();
  }
  ASSERT_TRUE(attempts.contains(success)) << "no grasp_attempt event for the success";
  const json& g = attempts[success];
  const double tilt = g["tilt_rad"].get<double>();
  EXPECT_GE(std::abs(tilt), 0.3 - 1e-6) << g.dump();
  // The tool's top (the flange, 0.155 m up its axis from the tcp) stands off the wall's side:
  // the wall runs along x at y = 0.1385, beyond the target (y = 0.1).
  const Eigen::Vector3d p(g["p_W"][0], g["p_W"][1], g["p_W"][2]);
  const geometry::Pose T = geometry::graspPose(p, g["yaw_rad"].get<double>(), {tilt});
  const Eigen::Vector3d flange = T * Eigen::Vector3d(0, 0, -0.155);
  EXPECT_LT(flange.y(), p.y() - 0.03) << g.dump();
  EXPECT_NEAR(p.y(), 0.1, 0.02) << g.dump();
  const auto tags = inventory(*daemon_);
  ASSERT_TRUE(tags.contains(target)) << json(tags).dump(2);
  EXPECT_TRUE(insideBin(position(tags.at(target)), scene.place_bins[0]));
  expectIdleWithoutFault(*daemon_);
}

TEST_F(DaemonE2eTest, AProtectiveStopOnTheWayToAGraspIsBackedOutOfAndTheTaskGoesOn) {
  expectAProtectiveStopBackedOutOf(*daemon_);
}

}  // namespace
}  // namespace rfgrasp::e2e
