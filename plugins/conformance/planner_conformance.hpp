#pragma once
// The conformance suite every planner plugin must pass (GoogleTest, header-only). It loads the
// plugin by path through plugins/loader, exactly as the daemon does, and checks the Planner
// contract of plugins/sdk/planner.hpp on canned box-world problems (box_world.hpp):
//   - the descriptor names a planner, and the self-test passes;
//   - a step's waypoints are within the joint limits and each step within the velocity limits
//     over step_duration_s, ending with u_T = 0 (the last two waypoints equal);
//   - a pre-set cancel flag gives kCanceled promptly (no waypoints to execute);
//   - the same request twice on a fresh instance gives identical waypoints (fixed seed);
//   - a bad parameter is rejected with a message that names it;
//   - the instance and library unload when released (the copy is no longer mapped).
//
// Use:
//   INSTANTIATE_TEST_SUITE_P(MyPlanner, PlannerConformance,
//       ::testing::Values(rfgrasp::plugin::testing::PlannerConformanceParam{
//           "my_planner", "/path/to/libmy_planner.so", "/path/to/robot.urdf",
//           "{horizon: 4}", "{horizon: -3}", "horizon"}),
//       rfgrasp::plugin::testing::conformanceName);

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "plugins/loader/plugin_library.hpp"
#include "plugins/sdk/planner.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::plugin::testing {

struct PlannerConformanceParam {
  std::string name;             ///< the descriptor's name, and the test's
  std::string plugin_path;      ///< the shared object to load
  std::string urdf_path;        ///< the robot model the planner is configured with
  std::string params_yaml;      ///< valid parameters
  std::string bad_params_yaml;  ///< parameters with one bad value
  std::string bad_key;          ///< the key the error message must name
  double step_duration_s = 0.5;
};

inline std::string conformanceName(const ::testing::TestParamInfo<PlannerConformanceParam>& info) {
  return info.param.name;
}

class PlannerConformance : public ::testing::TestWithParam<PlannerConformanceParam> {
 protected:
  void SetUp() override {
    auto model = robot::RobotModel::loadFile(GetParam().urdf_path);
    ASSERT_TRUE(model.has_value()) << model.error().message;
    robot_ = std::make_shared<const robot::RobotModel>(std::move(*model));
    auto lib = PluginLibrary::open(GetParam().plugin_path, RFGRASP_PLUGIN_PLANNER);
    ASSERT_TRUE(lib.has_value()) << lib.error().message;
    library_ = *lib;
    context_.robot = robot_;
    context_.step_duration_s = GetParam().step_duration_s;
    context_.seed = 42;
    scene_ = occludedTagScene(*robot_);
    snapshot_ =
        makeSnapshot(*robot_, homeJointState(), scene_.world, scene_.regions, scene_.tag_p_W);
  }

  /// A fresh, configured instance.
  std::shared_ptr<Planner> configured() {
    auto planner = library_->createPlanner();
    EXPECT_TRUE(planner.has_value()) << (planner ? "" : planner.error().message);
    if (!planner) return nullptr;
    auto ok = (*planner)->configure(context_, GetParam().params_yaml);
    EXPECT_TRUE(ok.has_value()) << (ok ? "" : ok.error().message);
    return ok ? *planner : nullptr;
  }

  PlanRequest request(const belief::WorldSnapshot& s) const {
    PlanRequest r;
    r.snapshot = &s;
    r.time_budget_s = 5.0;
    return r;
  }

  /// Limits, velocity limits and u_T = 0 for a result that carries waypoints.
  void expectWithinLimits(const PlanResult& r, const JointVector& q0) const {
    if (r.waypoints.empty()) return;
    ASSERT_GE(r.waypoints.size(), 2u) << "a trajectory ends with u_T = 0, so it has two waypoints";
    const JointLimits& lim = robot_->limits();
    const JointVector max_step = context_.step_duration_s * lim.velocity_rad_s;
    JointVector prev = q0;
    for (std::size_t t = 0; t < r.waypoints.size(); ++t) {
      const JointVector& q = r.waypoints[t];
      ASSERT_TRUE(q.allFinite()) << "waypoint " << t + 1;
      for (int j = 0; j < kArmDof; ++j) {
        EXPECT_GE(q[j], lim.lower_rad[j]) << "waypoint " << t + 1 << " joint " << j;
        EXPECT_LE(q[j], lim.upper_rad[j]) << "waypoint " << t + 1 << " joint " << j;
        EXPECT_LE(std::abs(q[j] - prev[j]), max_step[j] * (1.0 + 1e-9))
            << "step " << t << " joint " << j << " exceeds the velocity limit";
      }
      prev = q;
    }
    EXPECT_EQ(r.waypoints.back(), r.waypoints[r.waypoints.size() - 2]) << "u_T must be 0";
  }

  std::shared_ptr<const robot::RobotModel> robot_;
  std::shared_ptr<PluginLibrary> library_;
  PlannerContext context_;
  OccludedTagScene scene_;
  belief::WorldSnapshot snapshot_;
};

TEST_P(PlannerConformance, DescriptorNamesAPlanner) {
  EXPECT_EQ(library_->info().kind, "planner");
  EXPECT_EQ(library_->info().name, GetParam().name);
  EXPECT_FALSE(library_->info().version.empty());
  EXPECT_FALSE(library_->info().build_id.empty());
}

TEST_P(PlannerConformance, SelfTestPasses) {
  auto planner = configured();
  ASSERT_TRUE(planner);
  auto ok = planner->selfTest();
  EXPECT_TRUE(ok.has_value()) << ok.error().message;
}

TEST_P(PlannerConformance, StepStaysWithinJointAndVelocityLimitsAndEndsAtRest) {
  auto planner = configured();
  ASSERT_TRUE(planner);
  const PlanResult r = planner->plan(request(snapshot_));
  EXPECT_EQ(r.outcome, PlanOutcome::kStep) << toString(r.outcome) << ": " << r.message;
  EXPECT_FALSE(r.waypoints.empty());
  expectWithinLimits(r, snapshot_.q);
}

TEST_P(PlannerConformance, LimitsHoldNearAJointLimitToo) {
  // The arm close to a joint limit: whatever the outcome, the waypoints stay inside.
  auto planner = configured();
  ASSERT_TRUE(planner);
  JointVector q = homeJointState();
  q[2] = robot_->limits().upper_rad[2] - 0.01;
  const belief::WorldSnapshot s =
      makeSnapshot(*robot_, q, scene_.world, scene_.regions, scene_.tag_p_W);
  const PlanResult r = planner->plan(request(s));
  expectWithinLimits(r, q);
}

TEST_P(PlannerConformance, PresetCancelGivesCanceledPromptly) {
  auto planner = configured();
  ASSERT_TRUE(planner);
  std::atomic<bool> cancel{true};
  PlanRequest req = request(snapshot_);
  req.cancel = &cancel;
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = planner->plan(req);
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.outcome, PlanOutcome::kCanceled) << toString(r.outcome) << ": " << r.message;
  EXPECT_TRUE(r.waypoints.empty());
  // Prompt: far below a plan's time budget (generous for loaded machines and sanitizers).
  EXPECT_LT(elapsed_s, 0.5);
}

TEST_P(PlannerConformance, SameRequestTwiceGivesIdenticalWaypoints) {
  auto a = configured();
  ASSERT_TRUE(a);
  const PlanResult first = a->plan(request(snapshot_));
  const PlanResult second = a->plan(request(snapshot_));
  auto b = configured();
  ASSERT_TRUE(b);
  const PlanResult third = b->plan(request(snapshot_));
  ASSERT_EQ(first.outcome, second.outcome);
  ASSERT_EQ(first.outcome, third.outcome);
  ASSERT_EQ(first.waypoints.size(), second.waypoints.size());
  ASSERT_EQ(first.waypoints.size(), third.waypoints.size());
  for (std::size_t t = 0; t < first.waypoints.size(); ++t) {
    EXPECT_EQ(first.waypoints[t], second.waypoints[t]) << "waypoint " << t + 1;
    EXPECT_EQ(first.waypoints[t], third.waypoints[t]) << "waypoint " << t + 1;
  }
}

TEST_P(PlannerConformance, RejectsABadParameterNamingIt) {
  auto planner = library_->createPlanner();
  ASSERT_TRUE(planner.has_value()) << planner.error().message;
  auto ok = (*planner)->configure(context_, GetParam().bad_params_yaml);
  ASSERT_FALSE(ok.has_value()) << "accepted " << GetParam().bad_params_yaml;
  EXPECT_NE(ok.error().message.find(GetParam().bad_key), std::string::npos) << ok.error().message;
  auto unknown = (*planner)->configure(context_, "{no_such_parameter_xyz: 1}");
  ASSERT_FALSE(unknown.has_value()) << "accepted an unknown key";
  EXPECT_NE(unknown.error().message.find("no_such_parameter_xyz"), std::string::npos)
      << unknown.error().message;
}

TEST_P(PlannerConformance, RefusesARequestWithoutASnapshot) {
  auto planner = configured();
  ASSERT_TRUE(planner);
  PlanRequest req;
  const PlanResult r = planner->plan(req);
  EXPECT_NE(r.outcome, PlanOutcome::kStep);
  EXPECT_TRUE(r.waypoints.empty());
  EXPECT_FALSE(r.message.empty());
}

TEST_P(PlannerConformance, UnloadsWhenReleased) {
  const std::string loaded = library_->info().loaded_path;
  {
    auto planner = configured();
    ASSERT_TRUE(planner);
    (void)planner->plan(request(snapshot_));
    library_.reset();
    EXPECT_TRUE(isMapped(loaded)) << "an instance keeps its library loaded";
  }
  EXPECT_FALSE(isMapped(loaded)) << "the plugin stayed mapped after its last instance went";
}

}  // namespace rfgrasp::plugin::testing
