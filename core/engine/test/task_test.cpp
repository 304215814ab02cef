#include "core/engine/task.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::engine {
namespace {

TEST(TaskSpecTest, RetrieveNeedsAValidEpc) {
  TaskSpec s;
  EXPECT_EQ(validate(s).error().message, "epc: a retrieve task needs the tag's EPC");
  s.epc_hex = "30340";
  EXPECT_NE(validate(s).error().message.find("expected 24 hexadecimal digits"), std::string::npos);
  s.epc_hex = "3034257BF7194E4000000001";
  EXPECT_TRUE(validate(s));
  s.bin = "bin-a";
  s.place_p_W = geometry::Vec3(0.5, 0.0, 0.1);
  EXPECT_FALSE(validate(s));
}

TEST(TaskSpecTest, SortAndInventoryRules) {
  TaskSpec s;
  s.kind = TaskKind::kSort;
  EXPECT_FALSE(validate(s));
  s.class_name = "soap";
  EXPECT_TRUE(validate(s));
  TaskSpec inv;
  inv.kind = TaskKind::kInventory;
  EXPECT_TRUE(validate(inv));
  inv.epc_hex = "3034257BF7194E4000000001";
  EXPECT_FALSE(validate(inv));
  TaskSpec limits;
  limits.kind = TaskKind::kInventory;
  limits.max_grasp_attempts = 0;
  EXPECT_NE(validate(limits).error().message.find("max_grasp_attempts"), std::string::npos);
}

TEST(TaskNamesTest, RoundTrip) {
  for (auto s : {TaskState::kQueued, TaskState::kRunning, TaskState::kSucceeded, TaskState::kFailed,
                 TaskState::kCanceled, TaskState::kInterrupted}) {
    EXPECT_EQ(taskStateFromString(toString(s)), s);
  }
  for (auto p : {Phase::kQueued, Phase::kLocalizing, Phase::kExploring, Phase::kGrasping,
                 Phase::kVerifying, Phase::kPlacing, Phase::kDone}) {
    EXPECT_EQ(phaseFromString(toString(p)), p);
  }
  EXPECT_FALSE(taskKindFromString("fetch").has_value());
  EXPECT_TRUE(isFinal(TaskState::kInterrupted));
  EXPECT_FALSE(isFinal(TaskState::kRunning));
}

}  // namespace
}  // namespace rfgrasp::engine
