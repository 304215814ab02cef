// The paper's metrics over hand-made trial results with known answers, the trial plan, and the
// record format.
#include "tools/rfgrasp-bench/paper_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "sim/drivers/sim_cell.hpp"
#include "tools/rfgrasp-bench/paper_bench.hpp"
#include "tools/rfgrasp-bench/paper_trial.hpp"

namespace rfgrasp::bench {
namespace {

// `lifted` grasps held something, `successes` of them the target.
TrialResult trial(int m, System sys, bool ok, double traveled, int attempts, int lifted,
                  int successes, bool explored = true) {
  TrialResult r;
  r.spec.suite = "table1";
  r.spec.m = m;
  r.spec.n = sim::paperObjectCount(m);
  r.spec.scenario = "M=" + std::to_string(m);
  r.spec.system = sys;
  r.succeeded = ok;
  r.state = ok ? "succeeded" : "failed";
  r.traveled_until_grasp_m = traveled;
  r.grasp_attempts = attempts;
  r.grasp_successes = successes;
  r.grasps_lifted = lifted;
  r.explored = explored;
  r.targets = 1;
  r.targets_placed = ok ? 1 : 0;
  return r;
}

TEST(PaperReportTest, MetricsFollowThePaper) {
  const std::vector<TrialResult> results = {
      trial(3, System::kRfGrasp, true, 1.0, 2, 2, 1),  // an item off the target, then it
      trial(3, System::kRfGrasp, true, 3.0, 1, 1, 1),
      trial(3, System::kRfGrasp, false, 7.0, 4, 1, 0),
      // Exploration failed: its grasps do not count towards efficiency.
      trial(3, System::kRfGrasp, false, 5.0, 3, 2, 0, /*explored=*/false),
      trial(3, System::kBaseline, true, 4.0, 4, 3, 1),
      trial(3, System::kBaseline, true, 8.0, 2, 1, 1),
  };
  const PaperSummary s = summarize(results, 12.0);
  ASSERT_EQ(s.scenarios.size(), 2u);
  const ScenarioSummary& rf = s.scenarios[0];
  EXPECT_EQ(rf.system, System::kRfGrasp);
  EXPECT_EQ(rf.trials, 4);
  EXPECT_EQ(rf.completed, 2);
  // Traveled distance over completed trials only: mean 2, sample std sqrt(2).
  EXPECT_DOUBLE_EQ(rf.traveled_mean_m, 2.0);
  EXPECT_DOUBLE_EQ(rf.traveled_std_m, std::sqrt(2.0));
  const SystemSummary& rs = s.systems.at(System::kRfGrasp);
  EXPECT_EQ(rs.grasps, 7);
  EXPECT_EQ(rs.successful_grasps, 4);
  EXPECT_EQ(rs.target_grasps, 2);
  EXPECT_DOUBLE_EQ(rs.grasp_efficiency, 4.0 / 7.0);
  EXPECT_DOUBLE_EQ(s.systems.at(System::kBaseline).grasp_efficiency, 4.0 / 6.0);
  // Targets: not all completed; RF travels 2 m against the baseline's 6 m (33% <= 50%).
  ASSERT_EQ(s.targets.size(), 4u);
  EXPECT_FALSE(s.targets[0].met);
  EXPECT_EQ(s.targets[0].detail, "2 of 4");
  EXPECT_TRUE(s.targets[1].met);
  EXPECT_EQ(s.targets[1].detail, "M=3: 33%");
  EXPECT_FALSE(s.targets[2].met);
  EXPECT_FALSE(s.targets[3].applicable);  // no generalized task ran
}

TEST(PaperReportTest, SkippedTrialsAreCountedApartAndTablesShowBothSources) {
  std::vector<TrialResult> results = {trial(0, System::kRfGrasp, true, 1.5, 1, 1, 1)};
  TrialResult skipped = trial(0, System::kBaseline, false, 0, 0, 0, 0, false);
  skipped.skipped = true;
  results.push_back(skipped);
  TrialResult gen = trial(0, System::kRfGrasp, true, 2.5, 2, 2, 1);
  gen.spec.suite = "generalized";
  gen.spec.scenario = "under_cover";
  gen.spec.m = -1;
  results.push_back(gen);
  const PaperSummary s = summarize(results, 1.0);
  ASSERT_EQ(s.scenarios.size(), 3u);
  EXPECT_EQ(s.scenarios[1].trials, 0);
  EXPECT_EQ(s.scenarios[1].skipped, 1);
  EXPECT_EQ(s.systems.count(System::kBaseline), 0u);
  const std::string md = table1Markdown(s);
  EXPECT_NE(md.find("| RF-Grasp (paper) | 10/10 | 10/10 | 10/10 | 10/10 | 10/10 | 10/10 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Baseline (paper) | 10/10 | 10/10 | 10/10 | 8/10 | 7/10 | 8/10 |"),
            std::string::npos);
  EXPECT_NE(md.find("| RF-Grasp (ours) | 1/1 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Baseline (ours) | skipped (1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| under_cover | RF-Grasp | 1/1 | 2.50 ± 0.00 | 5/5, 2.68 ± 0.98 m |"),
            std::string::npos)
      << md;
}

TEST(PaperReportTest, PairedDistanceComparesOnlyTheScenesBothSystemsCompleted) {
  const auto on = [](TrialResult r, std::uint64_t seed) {
    r.spec.seed = seed;
    return r;
  };
  const auto explored = [](TrialResult r, double exploring_m) {
    r.until_grasp.exploring_m = exploring_m;
    return r;
  };
  TrialResult skipped = on(trial(4, System::kBaseline, false, 0, 0, 0, 0, false), 4);
  skipped.skipped = true;
  const std::vector<TrialResult> results = {
      explored(on(trial(4, System::kRfGrasp, true, 2.0, 1, 1, 1), 1), 0.2),
      explored(on(trial(4, System::kBaseline, true, 6.0, 2, 1, 1), 1), 1.0),
      on(trial(4, System::kRfGrasp, true, 4.0, 1, 1, 1), 2),
      on(trial(4, System::kBaseline, true, 4.0, 1, 1, 1), 2),
      // Only one system completed these: not compared.
      on(trial(4, System::kRfGrasp, true, 9.0, 3, 3, 1), 3),
      on(trial(4, System::kBaseline, false, 1.0, 10, 0, 0), 3),
      on(trial(4, System::kRfGrasp, true, 8.0, 2, 2, 1), 4),
      skipped,
      on(trial(5, System::kRfGrasp, true, 3.0, 1, 1, 1), 1),
  };
  const PaperSummary s = summarize(results, 1.0);
  ASSERT_EQ(s.paired.size(), 1u);
  EXPECT_EQ(s.paired[0].m, 4);
  EXPECT_EQ(s.paired[0].pairs, 2);
  EXPECT_DOUBLE_EQ(s.paired[0].rf_grasp_mean_m, 3.0);
  EXPECT_DOUBLE_EQ(s.paired[0].baseline_mean_m, 5.0);
  EXPECT_DOUBLE_EQ(s.paired[0].rf_grasp_exploring_m, 0.1);
  EXPECT_DOUBLE_EQ(s.paired[0].baseline_exploring_m, 0.5);
  // The per-scenario means still take every completed trial: RF-Grasp 23/4 m at M=4.
  EXPECT_DOUBLE_EQ(s.scenarios[0].traveled_mean_m, 23.0 / 4.0);
  // Had they grasped alike: 5.0 - 0.5 + 0.1 = 4.6 m, 92% of the baseline's.
  EXPECT_NE(table1Markdown(s).find("| 4 | 2 | 3.00 | 5.00 | 60% | 0.10 | 0.50 | 92% |"),
            std::string::npos)
      << table1Markdown(s);
  EXPECT_EQ(toJson(s)["paired_distance"][0]["pairs"], 2);
  EXPECT_DOUBLE_EQ(toJson(s)["paired_distance"][0]["baseline_exploring_m"].get<double>(), 0.5);
}

TEST(PaperReportTest, WhereTheDistanceWentIsAveragedOverCompletedTrials) {
  std::vector<TrialResult> results = {
      trial(4, System::kRfGrasp, true, 3.0, 2, 2, 1),
      trial(4, System::kRfGrasp, true, 5.0, 3, 3, 1),
      trial(4, System::kRfGrasp, false, 9.0, 10, 4, 0),  // not completed: not averaged
  };
  results[0].until_grasp.exploring_m = 1.0;
  results[0].until_grasp.home_m = 2.0;
  results[1].until_grasp.exploring_m = 2.0;
  results[1].until_grasp.home_m = 1.0;
  results[1].until_grasp.grasping_m = 2.0;
  results[2].until_grasp.home_m = 9.0;
  const PaperSummary s = summarize(results, 1.0);
  ASSERT_EQ(s.scenarios.size(), 1u);
  const engine::TravelBreakdown& parts = s.scenarios[0].traveled_parts_mean_m;
  EXPECT_DOUBLE_EQ(parts.exploring_m, 1.5);
  EXPECT_DOUBLE_EQ(parts.home_m, 1.5);
  EXPECT_DOUBLE_EQ(parts.grasping_m, 1.0);
  EXPECT_DOUBLE_EQ(parts.set_aside_m, 0.0);
  const std::string md = table1Markdown(s);
  EXPECT_NE(md.find("| System | M | exploring_m | grasp_view_m | grasping_m | set_aside_m | "
                    "placing_m | home_m |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| RF-Grasp | 4 | 1.50 | 0.00 | 1.00 | 0.00 | 0.00 | 1.50 |"),
            std::string::npos)
      << md;
  const nlohmann::json j = toJson(s);
  EXPECT_DOUBLE_EQ(j["scenarios"][0]["traveled_parts_mean_m"]["home_m"].get<double>(), 1.5);
}

TEST(PaperReportTest, TrialRecordsRoundTrip) {
  TrialResult r = trial(4, System::kBaseline, false, 3.25, 5, 3, 2);
  r.spec.index = 17;
  r.spec.seed = 9401;
  r.failure_reason = "10 grasp attempts without the target";
  r.wall_s = 12.5;
  r.until_grasp.home_m = 1.25;
  r.until_grasp.grasping_m = 2.0;
  const auto back = trialFromJson(toJson(r));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->spec.index, 17);
  EXPECT_EQ(back->spec.seed, 9401u);
  EXPECT_EQ(back->spec.system, System::kBaseline);
  EXPECT_EQ(back->spec.m, 4);
  EXPECT_EQ(back->failure_reason, r.failure_reason);
  EXPECT_DOUBLE_EQ(back->traveled_until_grasp_m, 3.25);
  EXPECT_EQ(back->grasp_successes, 2);
  EXPECT_EQ(back->grasps_lifted, 3);
  EXPECT_DOUBLE_EQ(back->until_grasp.home_m, 1.25);
  EXPECT_DOUBLE_EQ(back->until_grasp.grasping_m, 2.0);
  EXPECT_DOUBLE_EQ(back->until_grasp.exploring_m, 0.0);
  EXPECT_FALSE(trialFromJson(nlohmann::json{{"index", 1}}));
  // What the simulator had in the bin travels too.
  r.targets_placed = 1;
  r.targets_in_bin = 0;
  const auto truth = trialFromJson(toJson(r));
  ASSERT_TRUE(truth);
  EXPECT_EQ(truth->targets_placed, 1);
  EXPECT_EQ(truth->targets_in_bin, 0);
}

TEST(PaperReportTest, FailedTrialsAreListedWithTheRoomTheirScenesLeaveAGrasp) {
  std::vector<TrialResult> results = {
      trial(5, System::kRfGrasp, true, 2.0, 1, 1, 1),
      trial(5, System::kRfGrasp, false, 6.0, 10, 2, 0),
      trial(5, System::kRfGrasp, true, 3.0, 2, 2, 1),
      trial(5, System::kBaseline, false, 4.0, 3, 1, 0),
      trial(5, System::kBaseline, true, 5.0, 2, 2, 1),
  };
  results[0].target_clearance_m = 0.05;   // the cap: 5 cm or more
  results[1].target_clearance_m = 0.004;  // under 1 cm
  results[1].spec.seed = 9507;
  results[1].failure_reason = "grasp limit reached: the arm | the wall";
  results[2].target_clearance_m = 0.012;   // 1-2 cm
  results[3].target_clearance_m = -0.003;  // every grasp meets a fixed body
  results[3].spec.seed = 9508;
  // results[4]: no clearance on record (a band of its own)
  const PaperSummary s = summarize(results, 1.0);
  ASSERT_EQ(s.failed.size(), 2u);
  EXPECT_EQ(s.failed[0].seed, 9507u);
  EXPECT_EQ(s.failed[0].system, System::kRfGrasp);
  EXPECT_EQ(s.failed[0].attempts, 10);
  EXPECT_DOUBLE_EQ(*s.failed[0].target_clearance_m, 0.004);
  EXPECT_EQ(s.failed[1].seed, 9508u);

  const auto band = [&](System sys, double from) -> const ClearanceBand* {
    for (const auto& b : s.clearance) {
      if (b.measured && b.system == sys && b.from_m == from) return &b;
    }
    return nullptr;
  };
  ASSERT_EQ(s.clearance.size(), 5u);  // the bands that hold trials only
  ASSERT_TRUE(band(System::kRfGrasp, 0.0));
  EXPECT_EQ(band(System::kRfGrasp, 0.0)->trials, 1);
  EXPECT_EQ(band(System::kRfGrasp, 0.0)->completed, 0);
  EXPECT_EQ(band(System::kRfGrasp, 0.01)->completed, 1);
  EXPECT_EQ(band(System::kRfGrasp, 0.05)->completed, 1);
  // The overlap has the lowest band; the trial without a clearance is counted apart.
  EXPECT_EQ(band(System::kBaseline, -1e9)->trials, 1);
  EXPECT_EQ(band(System::kBaseline, -1e9)->completed, 0);
  const auto unmeasured = std::find_if(s.clearance.begin(), s.clearance.end(),
                                       [](const ClearanceBand& b) { return !b.measured; });
  ASSERT_NE(unmeasured, s.clearance.end());
  EXPECT_EQ(unmeasured->system, System::kBaseline);
  EXPECT_EQ(unmeasured->trials, 1);
  EXPECT_EQ(unmeasured->completed, 1);

  const std::string md = table1Markdown(s);
  EXPECT_NE(md.find("| RF-Grasp | under 10 mm | 0/1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| RF-Grasp | 10-20 mm | 1/1 |"), std::string::npos);
  EXPECT_NE(md.find("| RF-Grasp | 50 mm or more | 1/1 |"), std::string::npos);
  EXPECT_NE(md.find("| Baseline | none (every grasp meets a fixed body) | 0/1 |"),
            std::string::npos);
  EXPECT_NE(md.find("| Baseline | not measured (no grasp in reach, or no scene built) | 1/1 |"),
            std::string::npos);
  // A reason's own bars do not break the table.
  EXPECT_NE(md.find("| table1 | M=5 | 9507 | RF-Grasp | 10 | 4.0 mm | grasp limit reached: the "
                    "arm / the wall |"),
            std::string::npos);
  EXPECT_NE(md.find("| 9508 | Baseline | 3 | overlaps 3.0 mm |"), std::string::npos);
  const auto j = toJson(s);
  EXPECT_EQ(j["failed"].size(), 2u);
  EXPECT_TRUE(j["completion_by_clearance"][0]["from_m"].is_number());
  EXPECT_TRUE(j["completion_by_clearance"][0]["measured"].get<bool>());
  EXPECT_FALSE(j["completion_by_clearance"].back()["measured"].get<bool>());
  EXPECT_TRUE(j["completion_by_clearance"].back()["from_m"].is_null());
  // A record carries its clearance, or null.
  const auto back = trialFromJson(bench::toJson(results[1]));
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(*back->target_clearance_m, 0.004);
  EXPECT_FALSE(trialFromJson(bench::toJson(results[4]))->target_clearance_m);
  // A room that is not a number is counted with the unmeasured, never dropped.
  std::vector<TrialResult> odd = {trial(5, System::kRfGrasp, true, 1.0, 1, 1, 1)};
  odd[0].target_clearance_m = std::nan("");
  const PaperSummary so = summarize(odd, 1.0);
  ASSERT_EQ(so.clearance.size(), 1u);
  EXPECT_FALSE(so.clearance[0].measured);
  EXPECT_EQ(so.clearance[0].trials, 1);
}

TEST(PaperTrialTest, ATargetCountsWhereTheSimulatorHasItInTheBin) {
  // A 24 x 30 x 15 cm bin at (0.4, -0.4), turned a quarter: its 30 cm side runs along world x.
  sim::Occluder bin;
  bin.name = "place_bin";
  bin.kind = sim::OccluderKind::kBin;
  bin.size_m = geometry::Vec3(0.24, 0.30, 0.15);
  bin.T_W_O = geometry::Pose::Identity();
  bin.T_W_O.linear() = Eigen::AngleAxisd(M_PI / 2, geometry::Vec3::UnitZ()).toRotationMatrix();
  bin.T_W_O.translation() = geometry::Vec3(0.4, -0.4, 0.0);
  const auto at = [](const std::string& name, const geometry::Vec3& p) {
    sim::BodyState b;
    b.name = name;
    b.group = name;
    b.T_W_B.translation() = p;
    return b;
  };
  sim::GroundTruth truth;
  truth.bodies = {
      at("in", {0.52, -0.4, 0.03}),       // 12 cm along world x: inside the 30 cm side
      at("falling", {0.4, -0.3, 0.35}),   // over the footprint, 20 cm above the rim
      at("beside", {0.4, -0.26, 0.03}),   // 14 cm along world y: beyond the 24 cm side
      at("too_high", {0.4, -0.4, 0.45}),  // 30 cm above the rim: held, not dropped
      at("under", {0.4, -0.4, -0.02}),    // below the table
  };
  const auto one = [&](const std::string& name) { return targetsInBin(bin, truth, {name}); };
  EXPECT_EQ(one("in").count, 1);
  EXPECT_EQ(one("in").outside, "");
  EXPECT_EQ(one("falling").count, 1);
  EXPECT_EQ(one("beside").count, 0);
  EXPECT_EQ(one("beside").outside, "'beside' lies at [0.400 -0.260 0.030], not in bin 'place_bin'");
  EXPECT_EQ(one("too_high").count, 0);
  EXPECT_EQ(one("under").count, 0);
  EXPECT_EQ(one("gone").outside, "'gone' is not in the world");
  // Several: the count, and where the first that is not in lies.
  const InBin all = targetsInBin(bin, truth, {"in", "beside", "falling", "under"});
  EXPECT_EQ(all.count, 2);
  EXPECT_EQ(all.outside, "'beside' lies at [0.400 -0.260 0.030], not in bin 'place_bin'");
}

TEST(PaperPlanTest, TableOneHasSixScenariosForBothSystemsOnSharedSeeds) {
  PaperBenchOptions o;
  o.trials = 2;
  auto plan = planTrials(o);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->size(), 6u * 2 * 2);
  for (std::size_t i = 0; i < plan->size(); i += 2) {
    EXPECT_EQ((*plan)[i].system, System::kRfGrasp);
    EXPECT_EQ((*plan)[i + 1].system, System::kBaseline);
    EXPECT_EQ((*plan)[i].seed, (*plan)[i + 1].seed);  // same scene, same initial pose
    EXPECT_GE((*plan)[i].seed, 9000u);
    EXPECT_EQ((*plan)[i].n, sim::paperObjectCount((*plan)[i].m));
  }
  o.suite = "generalized";
  plan = planTrials(o);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->size(), 3u * 2);  // RF-Grasp only
  o.suite = "bogus";
  auto bad = planTrials(o);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("--suite"), std::string::npos);
  o.suite = "table1";
  o.scenarios_dir = "/nonexistent-scenarios";
  bad = planTrials(o);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("--scenarios"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::bench
