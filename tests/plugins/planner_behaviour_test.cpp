// What the planner plugins do, loaded as the daemon loads them: on a box world with a wall
// hiding the tag, the RF planner's plan brings the tag's region into view (its tr(Σ) falls far
// below standing still's and the baseline's); paper Eq. 2 and the baseline's colour rule stop
// servoing; infeasible, no-progress and time-budget outcomes come back as results.
#include <gtest/gtest.h>

#include <iostream>

#include "plugins/loader/plugin_library.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::plugin::testing {
namespace {

std::string pluginPath(const std::string& name) {
  return std::string(RFGRASP_PLUGIN_DIR) + "/lib" + name + ".so";
}

class PlannerBehaviour : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                             "/configs/robots/ur5e_cell.urdf");
    ASSERT_TRUE(model.has_value()) << model.error().message;
    robot_ = std::make_shared<const robot::RobotModel>(std::move(*model));
    context_.robot = robot_;
    context_.step_duration_s = 0.5;
    rf_ = load("planner_rf_gbsp");
    gbsp_ = load("planner_gbsp");
    scene_ = occludedTagScene(*robot_);
    snapshot_ =
        makeSnapshot(*robot_, homeJointState(), scene_.world, scene_.regions, scene_.tag_p_W);
  }

  std::shared_ptr<Planner> load(const std::string& name, const std::string& params = "{}") {
    auto lib = PluginLibrary::open(pluginPath(name), RFGRASP_PLUGIN_PLANNER);
    EXPECT_TRUE(lib.has_value()) << (lib ? "" : lib.error().message);
    if (!lib) return nullptr;
    auto planner = (*lib)->createPlanner();
    EXPECT_TRUE(planner.has_value());
    if (!planner) return nullptr;
    auto ok = (*planner)->configure(context_, params);
    EXPECT_TRUE(ok.has_value()) << (ok ? "" : ok.error().message);
    return *planner;
  }

  PlanRequest request(const belief::WorldSnapshot& s) const {
    PlanRequest r;
    r.snapshot = &s;
    r.time_budget_s = 5.0;
    return r;
  }

  /// tr(Σ) of region m after observing from each waypoint (core/belief, independent of the
  /// planner).
  double traceAfter(const belief::WorldSnapshot& s, const std::vector<JointVector>& waypoints,
                    std::size_t m) const {
    return propagateAlong(*robot_, s, waypoints)[m].trace();
  }

  std::shared_ptr<const robot::RobotModel> robot_;
  PlannerContext context_;
  std::shared_ptr<Planner> rf_, gbsp_;
  OccludedTagScene scene_;
  belief::WorldSnapshot snapshot_;
};

TEST_F(PlannerBehaviour, TheCannedSceneHidesTheTagFromHome) {
  // The premise of the tests below: from home the tag's region is not seen.
  const std::vector<JointVector> still(6, snapshot_.q);
  EXPECT_GT(traceAfter(snapshot_, still, 0), 0.9 * snapshot_.regions[0].trace());
  EXPECT_LT(snapshot_.tag_visible_fraction, 0.1);
}

TEST_F(PlannerBehaviour, RfPlanBringsTheTagRegionIntoViewFasterThanBaselineAndStandingStill) {
  ASSERT_TRUE(rf_ && gbsp_);
  const PlanResult rf = rf_->plan(request(snapshot_));
  const PlanResult base = gbsp_->plan(request(snapshot_));
  ASSERT_EQ(rf.outcome, PlanOutcome::kStep) << rf.message;
  ASSERT_FALSE(base.waypoints.empty()) << toString(base.outcome) << ": " << base.message;
  ASSERT_EQ(rf.waypoints.size(), base.waypoints.size());
  const std::vector<JointVector> still(rf.waypoints.size(), snapshot_.q);
  const double tr_rf = traceAfter(snapshot_, rf.waypoints, 0);
  const double tr_base = traceAfter(snapshot_, base.waypoints, 0);
  const double tr_still = traceAfter(snapshot_, still, 0);
  EXPECT_LT(tr_rf, 0.2 * tr_still) << "rf " << tr_rf << " still " << tr_still;
  EXPECT_LT(tr_rf, 0.5 * tr_base) << "rf " << tr_rf << " baseline " << tr_base;
  // Falls faster: already after the first steps.
  const std::vector<JointVector> rf_first(rf.waypoints.begin(), rf.waypoints.begin() + 3);
  const std::vector<JointVector> base_first(base.waypoints.begin(), base.waypoints.begin() + 3);
  EXPECT_LT(traceAfter(snapshot_, rf_first, 0), traceAfter(snapshot_, base_first, 0));
  // A real move, printed for the log.
  EXPECT_GT((rf.waypoints.back() - snapshot_.q).norm(), 0.05);
  std::cout << "rf: " << rf.message << " (" << rf.solve_time_s * 1e3 << " ms)\n"
            << "baseline: " << base.message << " (" << base.solve_time_s * 1e3 << " ms)\n"
            << "tr(Sigma^1) after the horizon: rf " << tr_rf << ", baseline " << tr_base
            << ", standing still " << tr_still << "\n";
}

TEST_F(PlannerBehaviour, BaselineExploresTheLargestRegion) {
  ASSERT_TRUE(gbsp_);
  const PlanResult base = gbsp_->plan(request(snapshot_));
  ASSERT_EQ(base.outcome, PlanOutcome::kStep) << base.message;
  const std::vector<JointVector> still(base.waypoints.size(), snapshot_.q);
  EXPECT_LT(traceAfter(snapshot_, base.waypoints, 1), 0.5 * traceAfter(snapshot_, still, 1));
}

TEST_F(PlannerBehaviour, RecedingHorizonReachesTerminationFromBehindTheWall) {
  ASSERT_TRUE(rf_);
  // Execute the first waypoint of each plan, observe from there, replan: paper Eq. 2 fires.
  belief::WorldSnapshot s = snapshot_;
  PlanResult r;
  int steps = 0;
  for (; steps < 10; ++steps) {
    PlanRequest req = request(s);
    req.episode_step = steps;
    r = rf_->plan(req);
    if (r.outcome != PlanOutcome::kStep) break;
    const JointVector q = r.waypoints.front();
    std::vector<belief::GaussianRegion> regions = propagateAlong(*robot_, s, {&q, 1});
    s = makeSnapshot(*robot_, q, scene_.world, regions, scene_.tag_p_W);
  }
  EXPECT_EQ(r.outcome, PlanOutcome::kTerminated) << toString(r.outcome) << ": " << r.message;
  EXPECT_NE(r.termination, Termination::kNone);
  EXPECT_LE(steps, 6);
  EXPECT_GE(steps, 1);
}

TEST_F(PlannerBehaviour, TagInViewTerminatesTheRfPlanner) {
  ASSERT_TRUE(rf_);
  const OccludedTagScene open = visibleTagScene(*robot_);
  const belief::WorldSnapshot s =
      makeSnapshot(*robot_, homeJointState(), open.world, open.regions, open.tag_p_W);
  ASSERT_GT(s.tag_visible_fraction, 0.1);
  const PlanResult r = rf_->plan(request(s));
  EXPECT_EQ(r.outcome, PlanOutcome::kTerminated);
  EXPECT_EQ(r.termination, Termination::kTagVisible) << r.message;
  EXPECT_TRUE(r.waypoints.empty());
}

TEST_F(PlannerBehaviour, ConvergedCovarianceTerminatesTheRfPlanner) {
  ASSERT_TRUE(rf_);
  std::vector<belief::GaussianRegion> regions = scene_.regions;
  regions[0] =
      makeRegion(scene_.tag_p_W, geometry::Vec3(0.03, 0.03, 0.03), 600, true);  // tr 0.0027
  const belief::WorldSnapshot s =
      makeSnapshot(*robot_, homeJointState(), scene_.world, regions, scene_.tag_p_W);
  ASSERT_LT(s.tag_visible_fraction, 0.1);
  const PlanResult r = rf_->plan(request(s));
  EXPECT_EQ(r.outcome, PlanOutcome::kTerminated);
  EXPECT_EQ(r.termination, Termination::kCovarianceConverged) << r.message;
}

TEST_F(PlannerBehaviour, BaselineIgnoresRfButStopsOnTargetColour) {
  ASSERT_TRUE(gbsp_);
  const OccludedTagScene open = visibleTagScene(*robot_);
  const belief::WorldSnapshot s =
      makeSnapshot(*robot_, homeJointState(), open.world, open.regions, open.tag_p_W);
  PlanRequest req = request(s);
  req.target_color_pixels = 100;  // the paper's rule: more than 100
  EXPECT_NE(gbsp_->plan(req).outcome, PlanOutcome::kTerminated);
  req.target_color_pixels = 101;
  const PlanResult r = gbsp_->plan(req);
  EXPECT_EQ(r.outcome, PlanOutcome::kTerminated);
  EXPECT_EQ(r.termination, Termination::kTargetColorSeen);
  auto strict = load("planner_gbsp", "{target_color_pixels: 500}");
  ASSERT_TRUE(strict);
  EXPECT_NE(strict->plan(req).outcome, PlanOutcome::kTerminated);
}

TEST_F(PlannerBehaviour, ArmBuriedInAnObstacleIsInfeasible) {
  ASSERT_TRUE(rf_);
  BoxWorld world = scene_.world;
  const geometry::Vec3 eye = snapshot_.T_W_C.translation();
  world.boxes.push_back(
      {eye - geometry::Vec3(0.9, 0.9, 0.45), eye + geometry::Vec3(0.9, 0.9, 0.9)});
  // Regions outside the solid so that the snapshot stays meaningful.
  const belief::WorldSnapshot s =
      makeSnapshot(*robot_, homeJointState(), world, scene_.regions, scene_.tag_p_W);
  const PlanResult r = rf_->plan(request(s));
  EXPECT_EQ(r.outcome, PlanOutcome::kInfeasible) << toString(r.outcome) << ": " << r.message;
  EXPECT_TRUE(r.waypoints.empty());
}

TEST_F(PlannerBehaviour, RegionSealedInABoxGivesNoProgress) {
  ASSERT_TRUE(gbsp_);
  const geometry::Vec3 eye = snapshot_.T_W_C.translation();
  const geometry::Vec3 c(eye.x(), eye.y(), 0.15);
  BoxWorld world;
  world.boxes.push_back(
      {c - geometry::Vec3(0.15, 0.15, 0.15), c + geometry::Vec3(0.15, 0.15, 0.15)});
  const belief::WorldSnapshot s = makeSnapshot(
      *robot_, homeJointState(), world, {makeRegion(c, geometry::Vec3(0.05, 0.05, 0.05), 900)});
  const PlanResult r = gbsp_->plan(request(s));
  EXPECT_EQ(r.outcome, PlanOutcome::kNoProgress) << toString(r.outcome) << ": " << r.message;
}

TEST_F(PlannerBehaviour, ExhaustedTimeBudgetReturnsTheBestTrajectorySoFar) {
  ASSERT_TRUE(rf_);
  // The tag just outside the view, nothing in the way: the RF seed is feasible, so Ipopt's first
  // evaluation already is a best trajectory to return.
  const geometry::Vec3 eye = snapshot_.T_W_C.translation();
  const geometry::Vec3 tag(eye.x(), eye.y() + 0.3, 0.02);
  const belief::WorldSnapshot s =
      makeSnapshot(*robot_, homeJointState(), BoxWorld{},
                   {makeRegion(tag, geometry::Vec3(0.06, 0.06, 0.03), 600, true)}, tag);
  ASSERT_LT(s.tag_visible_fraction, 0.1);
  PlanRequest req = request(s);
  req.time_budget_s = 0.0;
  const PlanResult r = rf_->plan(req);
  EXPECT_EQ(r.outcome, PlanOutcome::kTimeBudgetExceeded) << r.message;
  ASSERT_FALSE(r.waypoints.empty()) << r.message;
  const std::vector<JointVector> still(r.waypoints.size(), s.q);
  EXPECT_LT(traceAfter(s, r.waypoints, 0), traceAfter(s, still, 0));
  EXPECT_EQ(r.waypoints.back(), r.waypoints[r.waypoints.size() - 2]);
  // With time, the same problem is solved.
  req.time_budget_s = 5.0;
  EXPECT_EQ(rf_->plan(req).outcome, PlanOutcome::kStep);
}

}  // namespace
}  // namespace rfgrasp::plugin::testing
