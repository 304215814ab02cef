// The paper bench's ablations: what each changes in the cell config, and that RF-Grasp then
// runs alone.
#include "tools/rfgrasp-bench/ablation.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "plugins/dqn_core/q_network.hpp"
#include "tools/rfgrasp-bench/paper_bench.hpp"

namespace rfgrasp::bench {
namespace {

namespace fs = std::filesystem;

TEST(AblationTest, ParamsAreMergedIntoTheSlotsMapping) {
  auto p = withParam("{horizon: 5, weights: a.pt}", "weights", "'b.pt'");
  ASSERT_TRUE(p) << p.error().message;
  const YAML::Node n = YAML::Load(*p);
  EXPECT_EQ(n["horizon"].as<int>(), 5);
  EXPECT_EQ(n["weights"].as<std::string>(), "b.pt");
  auto empty = withParam("", "attention", "false");
  ASSERT_TRUE(empty);
  EXPECT_FALSE(YAML::Load(*empty)["attention"].as<bool>());
  EXPECT_FALSE(withParam("[1, 2]", "attention", "false"));
}

TEST(AblationTest, EachVariantChangesItsOnePart) {
  const std::string dir = (fs::temp_directory_path() / "rfgrasp_ablation_test").string();
  fs::remove_all(dir);
  config::CellConfig none;
  ASSERT_TRUE(applyAblation("none", none, dir));
  EXPECT_EQ(none.plugins.grasp_policy.params_yaml,
            config::CellConfig{}.plugins.grasp_policy.params_yaml);
  EXPECT_FALSE(none.engine.max_servo_steps);

  config::CellConfig fixed;
  ASSERT_TRUE(applyAblation("fixed_view", fixed, dir));
  EXPECT_EQ(fixed.engine.max_servo_steps, 0);

  config::CellConfig blind;
  ASSERT_TRUE(applyAblation("no_attention", blind, dir));
  EXPECT_FALSE(YAML::Load(blind.plugins.grasp_policy.params_yaml)["attention"].as<bool>());

  // A fresh network the policy loads, written where the run keeps its files.
  config::CellConfig untrained;
  ASSERT_TRUE(applyAblation("untrained", untrained, dir));
  const auto weights =
      YAML::Load(untrained.plugins.grasp_policy.params_yaml)["weights"].as<std::string>();
  EXPECT_EQ(fs::path(weights).parent_path(), fs::absolute(dir));
  EXPECT_TRUE(dqn::QNetwork::load(weights)) << weights;
  fs::remove_all(dir);

  config::CellConfig bad;
  auto unknown = applyAblation("no_rf", bad, dir);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("untrained, fixed_view, no_attention"), std::string::npos)
      << unknown.error().message;
}

TEST(AblationTest, AnAblationRunsRfGraspAlone) {
  PaperBenchOptions o;
  o.trials = 1;
  o.seed = 100;
  auto both = planTrials(o);
  ASSERT_TRUE(both);
  o.ablation = "untrained";
  auto alone = planTrials(o);
  ASSERT_TRUE(alone);
  EXPECT_EQ(alone->size() * 2, both->size());
  for (const TrialSpec& s : *alone) EXPECT_EQ(s.system, System::kRfGrasp);
}

}  // namespace
}  // namespace rfgrasp::bench
