// decide() of the DQN grasp policy on the canned one-block heightmaps (0.6 m square at 2 mm):
// attention, 224 px crop, the Q-network over all 16 rotations, the best action. Weights: the
// shipped RF weights when RFGRASP_WEIGHTS_DIR holds them, else a fresh network (same cost).
//
//   ./plugins/grasp_rf_dqn/grasp_decide_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "plugins/dqn_core/dqn_policy.hpp"

namespace {

using rfgrasp::geometry::Vec3;
namespace dqn = rfgrasp::dqn;

std::string weightsPath() {
  const std::filesystem::path shipped =
      std::filesystem::path(RFGRASP_WEIGHTS_DIR) / "grasp_rf_dqn.pt";
  if (std::filesystem::exists(shipped) && dqn::QNetwork::load(shipped.string())) {
    return shipped.string();
  }
  const auto fresh = std::filesystem::temp_directory_path() / "rfgrasp_decide_bench.pt";
  auto net = dqn::QNetwork::create(1);
  if (!net || !net->save(fresh.string())) return "";
  return fresh.string();
}

void BM_Decide(benchmark::State& state, dqn::AttentionKind kind) {
  dqn::DqnGraspPolicy policy(kind, "unused.pt");
  const std::string params =
      "weights: " + weightsPath() + "\nthreads: " + std::to_string(state.range(0)) + "\n";
  if (auto ok = policy.configure({}, params); !ok) {
    state.SkipWithError(ok.error().message.c_str());
    return;
  }
  const Vec3 block(0.7, -0.05, 0.025);
  const auto maps = dqn::cannedBlockMaps(block, Vec3(0.05, 0.05, 0.05));
  rfgrasp::plugin::GraspRequest req;
  req.maps = &maps;
  req.tag.seen = true;
  req.tag.p_W = block;
  req.tag.Sigma_p = rfgrasp::geometry::Mat3::Identity() * 1e-4;
  req.target_color = Vec3(0.1, 0.6, 0.15);
  for (auto _ : state) {
    auto d = policy.decide(req);
    if (!d) {
      state.SkipWithError(d.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(d->q_value);
  }
}

BENCHMARK_CAPTURE(BM_Decide, rf, dqn::AttentionKind::kRf)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Decide, color, dqn::AttentionKind::kColor)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
