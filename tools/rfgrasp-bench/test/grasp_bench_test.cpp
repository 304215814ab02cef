// `rfgrasp-bench grasp` as a user runs it: two episodes per plugin end with a JSON report whose
// counts add up, and a plugin that does not exist is named in the error.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::filesystem::path tmp(const std::string& what) {
  return std::filesystem::temp_directory_path() /
         ("rfgrasp-grasp-bench-" + what + "-" + std::to_string(::getpid()));
}

TEST(GraspBenchTest, TwoEpisodesPerPluginReportConsistentCounts) {
  const auto out = tmp("out"), err = tmp("err");
  const std::string cmd = std::string(RFGRASP_BENCH_PATH) +
                          " grasp --trials 2 --seed 9000 --json --plugin-dir " +
                          RFGRASP_PLUGIN_DIR + " > " + out.string() + " 2> " + err.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readFile(err);
  const auto doc = nlohmann::json::parse(readFile(out));
  EXPECT_EQ(doc.at("trials"), 2);
  for (const char* name : {"grasp_rf_dqn", "grasp_color_dqn"}) {
    SCOPED_TRACE(name);
    const auto& p = doc.at("plugins").at(name);
    EXPECT_EQ(p.at("episodes"), 2);
    const int grasps = p.at("grasps"), ok = p.at("successful_grasps"), targets = p.at("targets");
    const int refusals = p.at("refusals");
    EXPECT_LE(ok, grasps);
    EXPECT_LE(targets, 2);
    EXPECT_LE(grasps + refusals, 2 * 10);  // a refusal is an attempt that executes nothing
    EXPECT_DOUBLE_EQ(p.at("grasp_efficiency").get<double>(),
                     grasps ? static_cast<double>(ok) / grasps : 0.0);
    EXPECT_DOUBLE_EQ(p.at("target_success_rate").get<double>(), targets / 2.0);
    EXPECT_DOUBLE_EQ(p.at("attempts_mean").get<double>(), (grasps + refusals) / 2.0);
    EXPECT_GT(p.at("inference_ms_median").get<double>(), 0.0);
  }
  std::filesystem::remove(out);
  std::filesystem::remove(err);
}

TEST(GraspBenchTest, AMissingPluginIsNamed) {
  const auto err = tmp("missing");
  const std::string cmd = std::string(RFGRASP_BENCH_PATH) +
                          " grasp --trials 1 --plugin grasp_no_such --plugin-dir " +
                          RFGRASP_PLUGIN_DIR + " > /dev/null 2> " + err.string();
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string text = readFile(err);
  EXPECT_NE(text.find("libgrasp_no_such.so"), std::string::npos) << text;
  std::filesystem::remove(err);
}

}  // namespace
