// Frame time of a 640x480 RGB-D render of a generated M = 5, N = 15 scene from the initial
// camera: all threads, 16-ray packets, every sensor effect on (the target is <= 30 ms on the
// 2-core machine), against baselines measured in the same run: one thread, 8-ray packets, no
// sensor effects (noise, edges, shadows, lighting), the independent world's stereo artefacts
// (correlated noise and holes, depth_artifacts.hpp), and moving every object before each frame.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>

#include "sim/render/renderer.hpp"
#include "sim/scene/generator.hpp"
#include "sim/scene/nominal_camera.hpp"

namespace rfgrasp::sim {
namespace {

struct Fixture {
  Scene scene;
  Pose T_W_C;
  Fixture() {
    GeneratorOptions opt;
    opt.num_occluders = 5;
    opt.seed = 1;
    auto s = generateScenario(opt);
    RFGRASP_CHECK(s.has_value(), "benchmark scene generation failed");
    scene = *s;
    T_W_C = nominalCameraPose(scene.initial_q);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void renderLoop(benchmark::State& state, int threads, const RenderOptions& opt, int packet = 16) {
  auto r = Renderer::create(RendererConfig{threads, packet});
  RFGRASP_CHECK(r.has_value(), "renderer creation failed");
  const auto prims = scenePrimitives(fixture().scene);
  r->setScene(prims);
  std::mt19937_64 rng(1);
  const hw::CameraIntrinsics K;
  for (auto _ : state) {
    auto frame = r->render(fixture().T_W_C, K, opt, rng);
    benchmark::DoNotOptimize(frame.depth_m.data());
  }
  state.counters["instances"] = r->instanceCount();
}

void BM_RenderFull(benchmark::State& state) { renderLoop(state, 0, RenderOptions{}); }
void BM_RenderSingleThread(benchmark::State& state) { renderLoop(state, 1, RenderOptions{}); }
void BM_RenderPackets8(benchmark::State& state) { renderLoop(state, 0, RenderOptions{}, 8); }
void BM_RenderNoEffects(benchmark::State& state) {
  RenderOptions opt;
  opt.depth_noise = false;
  opt.invalidate_edges = false;
  opt.shadows = false;
  opt.lighting_variation = false;
  opt.color_noise_levels = 0.0;
  renderLoop(state, 0, opt);
}

void BM_RenderStereoArtifacts(benchmark::State& state) {
  RenderOptions opt;
  opt.stereo_noise.enabled = true;
  opt.depth_holes.enabled = true;
  renderLoop(state, 0, opt);
}

// Moving every object and re-rendering (what the physics loop does each frame).
void BM_MoveAndRender(benchmark::State& state) {
  auto r = Renderer::create();
  RFGRASP_CHECK(r.has_value(), "renderer creation failed");
  auto prims = scenePrimitives(fixture().scene);
  r->setScene(prims);
  std::mt19937_64 rng(1);
  const hw::CameraIntrinsics K;
  double dz = 0.0;
  for (auto _ : state) {
    dz = dz > 0.0 ? 0.0 : 1e-3;
    for (auto& p : prims) {
      if (p.label >= labels::kObjectBase && p.label < labels::kOccluderBase)
        p.T_W_P.translation().z() += dz - 0.5e-3;
    }
    r->setScene(prims);
    auto frame = r->render(fixture().T_W_C, K, RenderOptions{}, rng);
    benchmark::DoNotOptimize(frame.depth_m.data());
  }
}

BENCHMARK(BM_RenderFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RenderSingleThread)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RenderPackets8)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RenderNoEffects)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RenderStereoArtifacts)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_MoveAndRender)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Prints the ratios of the runs above against the full render, measured in this process.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations == 0) continue;
      times_[run.benchmark_name()] = run.GetAdjustedRealTime();
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto full = times_.find("BM_RenderFull/min_time:2.000");
    if (full == times_.end()) return;
    std::printf("\nratios against BM_RenderFull (%.2f ms/frame, 640x480):\n", full->second);
    for (const auto& [name, t] : times_)
      std::printf("  %-40s %.2fx\n", name.c_str(), t / full->second);
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace
}  // namespace rfgrasp::sim

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  rfgrasp::sim::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
