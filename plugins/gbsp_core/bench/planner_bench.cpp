// Plan-step timing on the canned occluded-tag scene (plugins/sdk/testing/box_world.hpp): one
// cost+gradient evaluation, one Ipopt solve, and a whole plan through each plugin as the daemon
// loads it. Run: planner_bench [--benchmark_filter=...]; compare the RF and baseline numbers of
// the same run.
#include <benchmark/benchmark.h>

#include "plugins/gbsp_core/gbsp_core.hpp"
#include "plugins/loader/plugin_library.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::gbsp {
namespace {

namespace kit = plugin::testing;

struct Fixture {
  Fixture() {
    auto model = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                             "/configs/robots/ur5e_cell.urdf");
    RFGRASP_CHECK(model.has_value(), "cell URDF");
    robot = std::make_shared<const robot::RobotModel>(std::move(*model));
    scene = kit::occludedTagScene(*robot);
    snapshot =
        kit::makeSnapshot(*robot, kit::homeJointState(), scene.world, scene.regions, scene.tag_p_W);
  }
  HorizonProblem problem(int horizon) const {
    HorizonProblem::Setup s;
    s.robot = robot.get();
    s.snapshot = &snapshot;
    s.frustum = kit::snapshotFrustum(snapshot);
    s.horizon = horizon;
    for (int t = 0; t < horizon; ++t) s.beta.push_back({1000.0, 100.0});
    s.max_step_rad = 0.3 * 0.5 * robot->limits().velocity_rad_s;
    return HorizonProblem(s);
  }
  std::shared_ptr<const robot::RobotModel> robot;
  kit::OccludedTagScene scene;
  belief::WorldSnapshot snapshot;
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_CostAndGradient(benchmark::State& state) {
  const HorizonProblem p = fixture().problem(static_cast<int>(state.range(0)));
  std::vector<double> u(p.numVariables(), 0.01), g(p.numVariables());
  for (auto _ : state) benchmark::DoNotOptimize(p.cost(u, g));
}
BENCHMARK(BM_CostAndGradient)->Arg(5)->Arg(10);

void BM_IpoptSolve(benchmark::State& state) {
  const Fixture& f = fixture();
  const HorizonProblem p = f.problem(static_cast<int>(state.range(0)));
  const std::vector<double> seed =
      straightLineSeed(*f.robot, f.snapshot.q, f.scene.tag_p_W, p.setup().horizon, 0.35, 0.12,
                       p.setup().max_step_rad);
  SolveOptions options;
  options.max_iterations = static_cast<int>(state.range(1));
  int iterations = 0;
  for (auto _ : state) iterations = solveHorizon(p, seed, options).iterations;
  state.counters["ipopt_iterations"] = iterations;
}
// {horizon, iteration cap}: cap 1 shows the fixed cost of a solve.
BENCHMARK(BM_IpoptSolve)
    ->Args({5, 1})
    ->Args({5, 60})
    ->Args({10, 60})
    ->Unit(benchmark::kMillisecond);

void BM_PluginPlan(benchmark::State& state, const char* name) {
  const Fixture& f = fixture();
  auto lib = plugin::PluginLibrary::open(std::string(RFGRASP_PLUGIN_DIR) + "/lib" + name + ".so",
                                         RFGRASP_PLUGIN_PLANNER);
  RFGRASP_CHECK(lib.has_value(), "plugin loads");
  auto planner = (*lib)->createPlanner();
  RFGRASP_CHECK(planner.has_value(), "planner instance");
  plugin::PlannerContext context;
  context.robot = f.robot;
  RFGRASP_CHECK((*planner)->configure(context, "{}").has_value(), "configure");
  plugin::PlanRequest request;
  request.snapshot = &f.snapshot;
  request.time_budget_s = 5.0;
  plugin::PlanResult r;
  for (auto _ : state) r = (*planner)->plan(request);
  state.counters["ipopt_iterations"] = r.iterations;
  state.counters["step"] = r.outcome == plugin::PlanOutcome::kStep ? 1 : 0;
}
BENCHMARK_CAPTURE(BM_PluginPlan, rf_gbsp, "planner_rf_gbsp")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PluginPlan, gbsp, "planner_gbsp")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rfgrasp::gbsp

BENCHMARK_MAIN();
