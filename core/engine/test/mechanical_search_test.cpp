// The engine in-process on the simulated cell with scripted plugins: each phase, each way a
// task ends, and what the engine reports on the way.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/engine/test/engine_fixture.hpp"
#include "core/rf/epc.hpp"
#include "plugins/testing/scripted_grasp_policies.hpp"
#include "plugins/testing/scripted_planner.hpp"

namespace rfgrasp::engine::testing {
namespace {

using geometry::Vec3;
using plugin::testing::PlannerScript;
using plugin::testing::ScriptedPlanner;
using plugin::testing::SequenceGraspPolicy;

// Plans once (standing still), then its stop test fires: the task grasps from the first view.
std::shared_ptr<ScriptedPlanner> stopAtOnce() {
  return std::make_shared<ScriptedPlanner>(PlannerScript{.steps = 1});
}
// Grasps the target at its tag, straight down.
std::shared_ptr<SequenceGraspPolicy> atTheTag() {
  return std::make_shared<SequenceGraspPolicy>(std::vector<std::optional<Vec3>>{std::nullopt});
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(EngineTest, RetrievesTheTargetIntoTheBinThroughEveryPhase) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  const TaskReport r = run(retrieve());
  ASSERT_EQ(r.state, TaskState::kSucceeded) << r.failure_reason;
  EXPECT_EQ(r.grasp_attempts, 1);
  EXPECT_EQ(r.grasp_successes, 1);
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_TRUE(r.items[0].placed);
  EXPECT_EQ(observer_.phases,
            (std::vector<Phase>{Phase::kLocalizing, Phase::kExploring, Phase::kGrasping,
                                Phase::kVerifying, Phase::kPlacing}));
  // The fake clock moves a second per reading: every phase starts where the last ended, on a
  // whole second.
  ASSERT_EQ(r.phases.size(), 5u);
  for (std::size_t i = 0; i < r.phases.size(); ++i) {
    EXPECT_EQ(r.phases[i].start_s, std::round(r.phases[i].start_s));
    if (i > 0) {
      EXPECT_EQ(r.phases[i].start_s, r.phases[i - 1].end_s);
    }
  }
  const auto located = observer_.all<events::TagLocated>();
  ASSERT_GE(located.size(), 2u);  // before the search, and in the bin after the drop
  EXPECT_EQ(located.front().epc, kTargetEpc);
  EXPECT_LT((located.front().p_W - Vec3(0.62, 0.1, 0.05)).norm(), 0.03);
  const auto bin = sim_->scene().place_bins.front().T_W_O.translation();
  EXPECT_LT((located.back().p_W - bin).head<2>().norm(), 0.2);
  const auto success = observer_.all<events::GraspSuccess>();
  ASSERT_EQ(success.size(), 1u);
  EXPECT_EQ(success[0].epc, kTargetEpc);
  EXPECT_EQ(success[0].attempt, 1);
  EXPECT_EQ(observer_.all<events::PlannerStep>().size(), 2u);
  EXPECT_GT(r.traveled_until_grasp_m, 0.0);
  EXPECT_LE(r.traveled_until_grasp_m, r.traveled_m);
}

TEST_F(EngineTest, ATagTheReaderDoesNotHearFailsTheTaskAndAsksWhetherItIsInTheCell) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  const TaskReport r = run(retrieve("3034257BF7194E40000000FF"));
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(contains(r.failure_reason, "tag 3034257BF7194E40000000FF is not seen by the reader"))
      << r.failure_reason;
  EXPECT_TRUE(contains(r.failure_reason, "is it in the cell?")) << r.failure_reason;
  EXPECT_TRUE(r.cell_fault.empty());
  EXPECT_EQ(r.traveled_m, 0.0);
}

TEST_F(EngineTest, AReaderWithoutReadsIsACellFault) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  sim_->setReaderFailed(true);
  const TaskReport r = run(retrieve());
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(contains(r.cell_fault, "RF reader without reads")) << r.failure_reason;
}

TEST_F(EngineTest, APlannerThatFailsEndsTheTaskWithItsMessage) {
  const auto fault = std::filesystem::temp_directory_path() / "engine_test_planner_fault";
  std::ofstream(fault) << "fail";
  ASSERT_NO_FATAL_FAILURE(build(
      kSceneFile, std::make_shared<ScriptedPlanner>(PlannerScript{.fault_file = fault.string()}),
      atTheTag()));
  const TaskReport r = run(retrieve());
  std::filesystem::remove(fault);
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_EQ(r.failure_reason, "planner: test planner failure");
  EXPECT_EQ(r.grasp_attempts, 0);
}

TEST_F(EngineTest, EmptyPluginSlotsFailTheTaskAndSaySo) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, nullptr, atTheTag()));
  EXPECT_EQ(run(retrieve()).failure_reason,
            "the planner slot is empty: no planner plugin is loaded");
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), nullptr));
  EXPECT_EQ(run(retrieve()).failure_reason,
            "the grasp_policy slot is empty: no grasp policy is loaded");
}

TEST_F(EngineTest, RefusalsAreAttemptsThatMoveNothingUntilTheLimit) {
  ASSERT_NO_FATAL_FAILURE(
      build(kSceneFile, stopAtOnce(), std::make_shared<plugin::testing::RefusingGraspPolicy>()));
  const TaskReport r = run(retrieve(kTargetEpc, 2));
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_EQ(r.failure_reason,
            std::string("grasp limit reached: 2 attempts without a verified grasp of ") +
                kTargetEpc +
                "; the grasp policy last said: test refusal (the request carried 0 failed "
                "grasps)");
  EXPECT_EQ(r.grasp_attempts, 0);  // refusals execute nothing
  const auto refused = observer_.all<events::GraspRefused>();
  ASSERT_EQ(refused.size(), 2u);
  EXPECT_EQ(refused[1].attempt, 2);
  // After each refusal the task localizes and explores again, with the same planner (one per
  // target), whose stop test, once fired, fires at once.
  EXPECT_EQ(observer_.all<events::PlannerStep>().size(), 3u);
  EXPECT_EQ(observer_.all<events::TagLocated>().size(), 2u);
}

TEST_F(EngineTest, AGraspBeyondTheEnginesLeanIsRefusedWithTheNumbers) {
  ASSERT_NO_FATAL_FAILURE(
      build(kSceneFile, stopAtOnce(), std::make_shared<plugin::testing::OverleaningGraspPolicy>()));
  const TaskReport r = run(retrieve());
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(contains(r.failure_reason, "grasp policy: its grasp leans 0.6")) << r.failure_reason;
  EXPECT_TRUE(contains(r.failure_reason, "(tilt_rad 0.5, pitch_rad 0.5)")) << r.failure_reason;
  EXPECT_EQ(r.grasp_attempts, 0);
}

TEST_F(EngineTest, AnotherItemThatComesUpIsSetAsideAwayFromTheTarget) {
  // The first grasp closes on the blue can (its tag is no wanted one), the second on the target.
  // The can stands far from the view above the target: the engine looks at it from above and
  // asks again before the first grasp.
  const Vec3 can(kCanX_m, kCanY_m, 0.08);
  auto policy = std::make_shared<SequenceGraspPolicy>(
      std::vector<std::optional<Vec3>>{can, can, std::nullopt});
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), policy));
  const TaskReport r = run(retrieve());
  ASSERT_EQ(r.state, TaskState::kSucceeded) << r.failure_reason;
  EXPECT_EQ(r.grasp_attempts, 2);
  EXPECT_EQ(r.grasps_lifted, 2);
  EXPECT_EQ(r.grasp_successes, 1);
  ASSERT_EQ(observer_.all<events::GraspSiteView>().size(), 1u);
  EXPECT_LT((observer_.all<events::GraspSiteView>()[0].site_p_W - can).norm(), 1e-9);
  const auto other = observer_.all<events::GraspedOther>();
  ASSERT_EQ(other.size(), 1u);
  EXPECT_EQ(other[0].attempt, 1);
  const auto aside = observer_.all<events::SetAside>();
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_GE((aside[0].p_W - Vec3(0.62, 0.1, 0.0)).head<2>().norm(), 0.25);
  EXPECT_GT(r.until_grasp.set_aside_m, 0.0);
  const auto success = observer_.all<events::GraspSuccess>();
  ASSERT_EQ(success.size(), 1u);
  EXPECT_EQ(success[0].attempt, 2);
}

TEST_F(EngineTest, AProtectiveStopOnTheWayIsBackedOutOfAndTheTaskGoesOn) {
  // The grasp puts the fingertips onto the place bin's rim on the way down to the approach:
  // the arm backs out, the attempt fails, and the policy, shown that, refuses.
  ASSERT_NO_FATAL_FAILURE(
      build(kSceneFile, stopAtOnce(), std::make_shared<plugin::testing::BelowRimGraspPolicy>()));
  const TaskReport r = run(retrieve(kTargetEpc, 2));
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(r.cell_fault.empty()) << r.cell_fault;
  EXPECT_TRUE(contains(r.failure_reason, "the grasp policy last said: test: shown 1 failed grasps"))
      << r.failure_reason;
  const auto contact = observer_.all<events::Contact>();
  ASSERT_EQ(contact.size(), 1u);
  EXPECT_EQ(contact[0].recoveries_left, 1);
  const auto failed = observer_.all<events::GraspFailed>();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_TRUE(contains(failed[0].why,
                       "the arm met something during the approach to the grasp "
                       "and backed out"))
      << failed[0].why;
}

TEST_F(EngineTest, ATagThatRoseBesideAWallHeldIsPutBackNotPlaced) {
  // in-low-box.yaml: the fingers close on the wall of the low box the target stands in; its tag
  // rises as near as a held item's, but 6 mm of cardboard is no item.
  ASSERT_NO_FATAL_FAILURE(build("in-low-box.yaml", stopAtOnce(),
                                std::make_shared<plugin::testing::BoxWallGraspPolicy>(true)));
  const TaskReport r = run(retrieve("3034257BF400B7800000002F", 2));
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_EQ(r.grasps_lifted, 1);
  EXPECT_EQ(r.grasp_successes, 0);
  const auto along = observer_.all<events::LiftedWithOther>();
  ASSERT_EQ(along.size(), 1u);
  EXPECT_EQ(along[0].epc, "3034257BF400B7800000002F");
  EXPECT_TRUE(observer_.all<events::SetAside>().empty());
  EXPECT_TRUE(contains(r.failure_reason, "test: shown 1 immovable grasps of 1"))
      << r.failure_reason;
}

TEST_F(EngineTest, APlacedTagFoundElsewhereIsSearchedForAgain) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  // From the drop on, the reader hears the target where the blue can stands: it fell out.
  const hw::Epc target = *rf::parseEpcHex(kTargetEpc);
  const hw::Epc can = *rf::parseEpcHex(kCanEpc);
  observer_.on_phase = [&](Phase p) {
    if (p != Phase::kPlacing) return;
    rewrite_reads = [target, can](std::vector<hw::TagRead>& reads) {
      std::erase_if(reads, [&](const hw::TagRead& t) { return t.epc == target; });
      for (auto& t : reads) {
        if (t.epc == can) t.epc = target;
      }
    };
  };
  const TaskReport r = run(retrieve(kTargetEpc, 1));
  EXPECT_EQ(r.state, TaskState::kFailed);
  const auto missed = observer_.all<events::PlaceMissed>();
  ASSERT_EQ(missed.size(), 1u);
  EXPECT_EQ(missed[0].epc, kTargetEpc);
  EXPECT_EQ(missed[0].goal, "bin place_bin");
  EXPECT_LT((missed[0].p_W - Vec3(kCanX_m, kCanY_m, 0.1)).head<2>().norm(), 0.05);
  EXPECT_TRUE(contains(r.failure_reason, "grasp limit reached: 1 attempts")) << r.failure_reason;
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_FALSE(r.items[0].placed);
}

TEST_F(EngineTest, TheExplorationLimitEndsTheTask) {
  // A planner that turns the base a little more at every step and never stops.
  ASSERT_NO_FATAL_FAILURE(build(
      kSceneFile, std::make_shared<ScriptedPlanner>(PlannerScript{.horizon = 1, .step_rad = 0.05}),
      atTheTag()));
  TaskSpec spec = retrieve();
  spec.max_exploration_m = 0.05;
  const TaskReport r = run(spec);
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(contains(r.failure_reason, "exploration limit reached")) << r.failure_reason;
  EXPECT_TRUE(contains(r.failure_reason, "(limit 0.05 m) without a verified grasp"))
      << r.failure_reason;
  EXPECT_GT(r.exploration_m, 0.05);
  EXPECT_EQ(r.grasp_attempts, 0);
}

TEST_F(EngineTest, ACameraThatStopsIsACellFault) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  observer_.on_phase = [&](Phase p) {
    if (p == Phase::kExploring) sim_->setCameraFailed(true);
  };
  const TaskReport r = run(retrieve());
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(r.cell_fault.starts_with("camera without frames")) << r.cell_fault;
}

TEST_F(EngineTest, AGripperFaultDuringTheGraspIsACellFault) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  observer_.on_phase = [&](Phase p) {
    if (p == Phase::kGrasping) sim_->setGripperFault("test: finger jammed");
  };
  const TaskReport r = run(retrieve());
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_TRUE(r.cell_fault.starts_with("gripper fault")) << r.cell_fault;
  EXPECT_TRUE(contains(r.cell_fault, "finger jammed")) << r.cell_fault;
}

class EngineCancelTest : public EngineTest, public ::testing::WithParamInterface<Phase> {};

TEST_P(EngineCancelTest, ACancelInAnyPhaseEndsTheTaskThere) {
  ASSERT_NO_FATAL_FAILURE(build(kSceneFile, stopAtOnce(), atTheTag()));
  observer_.on_phase = [&](Phase p) {
    if (p == GetParam()) cancel_ = true;
  };
  const TaskReport r = run(retrieve());
  EXPECT_EQ(r.state, TaskState::kCanceled) << r.failure_reason;
  EXPECT_TRUE(r.failure_reason.starts_with("canceled by request")) << r.failure_reason;
  EXPECT_TRUE(r.cell_fault.empty());
  // The task stops at the first check after the cancel: in the phase, or where the next one
  // begins (exploring checks before its first frame, placing before its first motion).
  const auto at = std::find(observer_.phases.begin(), observer_.phases.end(), GetParam());
  ASSERT_NE(at, observer_.phases.end());
  EXPECT_LE(observer_.phases.end() - at, 2) << "more than one phase began after the cancel";
  // Nothing is grasped once the task is canceled before the grasp.
  if (GetParam() < Phase::kGrasping) {
    EXPECT_EQ(r.grasp_attempts, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Phases, EngineCancelTest,
                         ::testing::Values(Phase::kLocalizing, Phase::kExploring, Phase::kGrasping,
                                           Phase::kVerifying, Phase::kPlacing),
                         [](const auto& param_info) {
                           return std::string(toString(param_info.param));
                         });

}  // namespace
}  // namespace rfgrasp::engine::testing
