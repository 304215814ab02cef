// The paper's baseline (EngineConfig::Guidance::kColor) in-process on the simulated cell: not
// one RF read in its run, the grasp decided where exploration stopped, a lift verified by the
// target's colour in the gripper, and what is not the target set aside.
#include <gtest/gtest.h>

#include "core/engine/test/engine_fixture.hpp"
#include "plugins/testing/scripted_grasp_policies.hpp"
#include "plugins/testing/scripted_planner.hpp"

namespace rfgrasp::engine::testing {
namespace {

using geometry::Vec3;
using plugin::testing::PlannerScript;
using plugin::testing::ScriptedPlanner;
using plugin::testing::SequenceGraspPolicy;

// sort-open-table.yaml: block_a (the target, green) and the blue can, their centres.
const Vec3 kBlockA(0.62, 0.1, 0.025);
const Vec3 kCan(kCanX_m, kCanY_m, 0.08);
const Vec3 kGreen(0.12, 0.62, 0.2);

class ColorBaselineTest : public EngineTest {
 protected:
  // The engine colour-guided, counting what the reader is asked for once the cell is built.
  void buildColor(std::vector<std::optional<Vec3>> sites) {
    configure = [](EngineConfig& c) {
      c.guidance = EngineConfig::Guidance::kColor;
      c.target_color = kGreen;
    };
    ASSERT_NO_FATAL_FAILURE(build(kSceneFile,
                                  std::make_shared<ScriptedPlanner>(PlannerScript{.steps = 1}),
                                  std::make_shared<SequenceGraspPolicy>(std::move(sites))));
    rewrite_reads = [this](std::vector<hw::TagRead>&) { ++read_cycles_; };
  }
  int read_cycles_ = 0;
};

TEST_F(ColorBaselineTest, RetrievesWithoutOneRfReadAndVerifiesTheLiftByColour) {
  ASSERT_NO_FATAL_FAILURE(buildColor({kBlockA}));
  const TaskReport r = run(retrieve());
  ASSERT_EQ(r.state, TaskState::kSucceeded) << r.failure_reason;
  EXPECT_EQ(read_cycles_, 0);
  EXPECT_TRUE(observer_.all<events::TagLocated>().empty());
  // No localizing, and no grasp view: the grasp is decided from where exploration stopped.
  EXPECT_EQ(observer_.phases, (std::vector<Phase>{Phase::kExploring, Phase::kGrasping,
                                                  Phase::kVerifying, Phase::kPlacing}));
  EXPECT_TRUE(observer_.all<events::GraspView>().empty());
  EXPECT_EQ(r.until_grasp.grasp_view_m, 0.0);
  ASSERT_EQ(observer_.all<events::GraspSuccess>().size(), 1u);
  EXPECT_EQ(r.grasp_successes, 1);
  // The simulator's truth: the block is in the bin.
  const auto bin = sim_->scene().place_bins.front().T_W_O.translation();
  int found = 0;
  for (const auto& body : sim_->groundTruth().bodies) {
    if (body.name != "block_a") continue;
    ++found;
    EXPECT_LT((body.T_W_B.translation() - bin).head<2>().norm(), 0.15);
  }
  EXPECT_EQ(found, 1);
}

TEST_F(ColorBaselineTest, WhatDoesNotShowTheColourInTheGripperIsSetAside) {
  // The blue can first: no green between the fingers, so it goes aside; then the block.
  ASSERT_NO_FATAL_FAILURE(buildColor({kCan, kBlockA}));
  const TaskReport r = run(retrieve());
  ASSERT_EQ(r.state, TaskState::kSucceeded) << r.failure_reason;
  EXPECT_EQ(read_cycles_, 0);
  EXPECT_EQ(r.grasps_lifted, 2);
  const auto other = observer_.all<events::GraspedOther>();
  ASSERT_EQ(other.size(), 1u);
  EXPECT_EQ(other[0].attempt, 1);
  const auto aside = observer_.all<events::SetAside>();
  ASSERT_EQ(aside.size(), 1u);
  // Away from where the colour was seen (the block).
  EXPECT_GE((aside[0].p_W - kBlockA).head<2>().norm(), 0.25);
  const auto success = observer_.all<events::GraspSuccess>();
  ASSERT_EQ(success.size(), 1u);
  EXPECT_EQ(success[0].attempt, 2);
}

TEST_F(ColorBaselineTest, RunsRetrieveTasksOnlyAndNeedsTheColour) {
  ASSERT_NO_FATAL_FAILURE(buildColor({kBlockA}));
  TaskSpec sort;
  sort.kind = TaskKind::kSort;
  sort.class_name = "blocks";
  const TaskReport r = run(sort);
  EXPECT_EQ(r.state, TaskState::kFailed);
  EXPECT_NE(r.failure_reason.find("retrieve tasks only"), std::string::npos) << r.failure_reason;
  EXPECT_EQ(read_cycles_, 0);
}

}  // namespace
}  // namespace rfgrasp::engine::testing
