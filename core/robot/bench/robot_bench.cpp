// Calls per second of the RobotModel's kinematics. The DH closed form is the baseline that FK
// over the URDF chain is compared with; IK is reported as a multiple of one FK call.
#include <benchmark/benchmark.h>

#include <random>

#include "core/robot/robot_model.hpp"
#include "core/robot/ur_kinematics.hpp"

namespace {

using rfgrasp::JointVector;
using rfgrasp::robot::RobotModel;

const RobotModel& model() {
  static const RobotModel m = [] {
    auto r =
        RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) + "/configs/robots/ur5e_cell.urdf");
    RFGRASP_CHECK(r.has_value(), "cell URDF must load");
    return std::move(*r);
  }();
  return m;
}

std::vector<JointVector> configurations() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<JointVector> qs(1024);
  for (auto& q : qs)
    for (auto& v : q) v = u(rng);
  return qs;
}

void BM_FkDhBaseline(benchmark::State& state) {
  const auto qs = configurations();
  const auto dh = *model().urDh();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(rfgrasp::robot::urForward(dh, qs[i++ & 1023]));
  state.SetItemsProcessed(state.iterations());
}
void BM_FkUrdfChain(benchmark::State& state) {
  const auto qs = configurations();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(model().tcpPose(qs[i++ & 1023]));
  state.SetItemsProcessed(state.iterations());
}
void BM_Jacobian(benchmark::State& state) {
  const auto qs = configurations();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(model().jacobian(qs[i++ & 1023]));
  state.SetItemsProcessed(state.iterations());
}
void BM_IkAllSolutions(benchmark::State& state) {
  const auto qs = configurations();
  std::vector<rfgrasp::geometry::Pose> poses;
  for (const auto& q : qs) poses.push_back(model().tcpPose(q));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(model().inverseKinematics(poses[i++ & 1023]));
  state.SetItemsProcessed(state.iterations());
}
void BM_IkNearest(benchmark::State& state) {
  const auto qs = configurations();
  std::vector<rfgrasp::geometry::Pose> poses;
  for (const auto& q : qs) poses.push_back(model().tcpPose(q));
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    benchmark::DoNotOptimize(model().inverseKinematicsNearest(poses[k], qs[k]));
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_FkDhBaseline);
BENCHMARK(BM_FkUrdfChain);
BENCHMARK(BM_Jacobian);
BENCHMARK(BM_IkAllSolutions);
BENCHMARK(BM_IkNearest);

// Prints each benchmark's time as a ratio of the DH forward-kinematics baseline of this run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      const double t = r.GetAdjustedCPUTime();
      if (r.benchmark_name() == "BM_FkDhBaseline") baseline_ = t;
      if (baseline_ > 0) {
        GetOutputStream() << "  ratio " << r.benchmark_name()
                          << " / BM_FkDhBaseline = " << t / baseline_ << "\n";
      }
    }
  }

 private:
  double baseline_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
