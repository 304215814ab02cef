// The reduced paper run (one trial per scenario, both suites) as a user runs it: the tool
// finishes, every planned trial has a record (a trial may fail, but never crash or go missing),
// and the outputs are written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace {

TEST(PaperSmokeTest, OneTrialPerScenarioProducesEveryOutput) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("rfgrasp-paper-smoke-" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string cmd =
      std::string(RFGRASP_BENCH_PATH) +
      " paper --suite all --trials 1 --jobs 2 --trial-timeout 900 --plugin-dir " +
      RFGRASP_PLUGIN_DIR + " --out " + out.string() + " > " + (out.string() + ".stdout") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << out.string() << ".stdout";
  std::ifstream in(out / "results.json");
  ASSERT_TRUE(in.good());
  const auto doc = nlohmann::json::parse(in);
  const auto& trials = doc.at("trials");
  ASSERT_EQ(trials.size(), 6u * 2 + 3u);
  for (const auto& t : trials) {
    const std::string state = t.at("state");
    // Crashes, overruns and set-up errors are failures of the tool, not of the system measured.
    EXPECT_NE(state, "crashed") << t.dump();
    EXPECT_NE(state, "error") << t.dump();
    EXPECT_NE(state, "timeout") << t.dump();
    EXPECT_GE(t.at("traveled_m").get<double>(), 0.0);
    if (t.at("succeeded").get<bool>()) {
      EXPECT_GT(t.at("traveled_m").get<double>(), 0.0) << t.dump();
      EXPECT_GE(t.at("target_grasps").get<int>(), t.at("targets").get<int>()) << t.dump();
      EXPECT_GE(t.at("successful_grasps").get<int>(), t.at("target_grasps").get<int>()) << t.dump();
    }
  }
  EXPECT_EQ(doc.at("summary").at("targets").size(), 4u);
  std::ifstream md(out / "table1.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("| RF-Grasp (ours) |"), std::string::npos);
  EXPECT_NE(text.find("## Generalized tasks"), std::string::npos);
  std::ifstream png(out / "fig6.png", std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

}  // namespace
