// The shared GBSP optimisation: signed distance and gradients against core/belief and central
// differences, the cost against an independent belief propagation, and the RF seed.
#include "plugins/gbsp_core/gbsp_core.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/robot/test/robot_test_support.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::gbsp {
namespace {

namespace kit = plugin::testing;

class GbspCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = kit::occludedTagScene(robot_);
    snapshot_ = kit::makeSnapshot(robot_, kit::homeJointState(), scene_.world, scene_.regions,
                                  scene_.tag_p_W);
  }

  HorizonProblem::Setup setup(int horizon) const {
    HorizonProblem::Setup s;
    s.robot = &robot_;
    s.snapshot = &snapshot_;
    s.frustum = kit::snapshotFrustum(snapshot_);
    s.horizon = horizon;
    s.alpha = 0.3;
    for (int t = 0; t < horizon; ++t) s.beta.push_back({1000.0 + 100.0 * t, 100.0});
    s.max_step_rad = JointVector::Constant(0.3);
    // Soften the gate so that gradients are well away from zero at the test points.
    s.observation.sigmoid_slope_per_m = 20.0;
    return s;
  }

  std::vector<double> randomU(int horizon, double scale, unsigned seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> dist(-scale, scale);
    std::vector<double> u(kArmDof * horizon);
    for (double& v : u) v = dist(rng);
    return u;
  }

  robot::RobotModel robot_ = robot::test::loadCellModel();
  kit::OccludedTagScene scene_;
  belief::WorldSnapshot snapshot_;
};

TEST_F(GbspCoreTest, SignedDistanceMatchesCoreBeliefAndItsGradient) {
  const belief::Frustum f;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-0.6, 0.6), depth(-0.1, 1.8);
  for (int i = 0; i < 200; ++i) {
    const geometry::Vec3 x(lateral(rng), lateral(rng), depth(rng));
    const double r_hit = (i % 3 == 0) ? belief::OcclusionQuery::kNoHit : 0.2 + 0.005 * i;
    geometry::Vec3 g;
    const double sd = signedDistanceWithGradient(f, x, r_hit, &g);
    EXPECT_DOUBLE_EQ(sd, belief::truncatedSignedDistance<double>(f, x, r_hit)) << x.transpose();
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-7;
      geometry::Vec3 xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      const double fd = (belief::truncatedSignedDistance<double>(f, xp, r_hit) -
                         belief::truncatedSignedDistance<double>(f, xm, r_hit)) /
                        (2 * h);
      EXPECT_NEAR(g[k], fd, 1e-5) << "point " << x.transpose() << " axis " << k;
    }
  }
}

TEST_F(GbspCoreTest, CostEqualsIndependentBeliefPropagation) {
  const HorizonProblem problem(setup(4));
  const std::vector<double> u = randomU(4, 0.15, 7);
  // Σ_t α‖u_t‖² + Σ_t Σ_m β_t^m tr(Σ_t^m), Σ_t through core/belief's observeRegions.
  std::vector<belief::GaussianRegion> regions = snapshot_.regions;
  double expected = 0.0;
  const auto path = problem.jointPath(u);
  for (int t = 0; t < 4; ++t) {
    expected += 0.3 * Eigen::Map<const JointVector>(u.data() + 6 * t).squaredNorm();
    regions = belief::observeRegions(regions, robot_.cameraPose(path[t]), problem.setup().frustum,
                                     problem.setup().observation, snapshot_.occlusion.get());
    for (std::size_t m = 0; m < regions.size(); ++m)
      expected += problem.setup().beta[t][m] * regions[m].trace();
  }
  EXPECT_NEAR(problem.cost(u), expected, 1e-10 * std::abs(expected));
  const std::vector<double> traces = problem.finalTraces(u);
  ASSERT_EQ(traces.size(), regions.size());
  for (std::size_t m = 0; m < regions.size(); ++m)
    EXPECT_NEAR(traces[m], regions[m].trace(), 1e-15);
}

// The analytic gradient holds r_hit (the range to the first occluder on the camera ray)
// constant, as core/belief's model states; it is exact wherever r_hit does not change with q:
// here no ray toward a region meets a solid before it (walls removed).
TEST_F(GbspCoreTest, CostGradientMatchesCentralDifferences) {
  const int T = 3;
  snapshot_ = kit::makeSnapshot(robot_, kit::homeJointState(), kit::BoxWorld{}, scene_.regions,
                                scene_.tag_p_W);
  const HorizonProblem problem(setup(T));
  // Points along the RF seed (the tag region comes into view there) and around it.
  std::vector<double> base = straightLineSeed(robot_, snapshot_.q, scene_.tag_p_W, T, 0.35, 0.12,
                                              JointVector::Constant(0.3));
  for (unsigned trial = 0; trial < 3; ++trial) {
    std::vector<double> u = base;
    const std::vector<double> noise = randomU(T, 0.02, 11 + trial);
    for (std::size_t i = 0; i < u.size(); ++i) u[i] += noise[i];
    std::vector<double> grad(u.size());
    problem.cost(u, grad);
    double scale = 0.0;
    for (double g : grad) scale = std::max(scale, std::abs(g));
    ASSERT_GT(scale, 1e-3) << "the test point should have a non-trivial gradient";
    for (std::size_t i = 0; i < u.size(); ++i) {
      const double h = 1e-6;
      std::vector<double> up = u, um = u;
      up[i] += h;
      um[i] -= h;
      const double fd = (problem.cost(up) - problem.cost(um)) / (2 * h);
      EXPECT_NEAR(grad[i], fd, 1e-5 * scale + 1e-6) << "trial " << trial << " variable " << i;
    }
  }
}

TEST_F(GbspCoreTest, ConstraintJacobianMatchesCentralDifferences) {
  const int T = 3;
  const HorizonProblem problem(setup(T));
  const std::vector<double> u = randomU(T, 0.1, 5);
  const int m = problem.numConstraints(), nnz = problem.jacobianNonzeros();
  std::vector<int> rows(nnz), cols(nnz);
  problem.jacobianStructure(rows, cols);
  std::vector<double> g(m), values(nnz);
  problem.constraints(u, g, values);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, problem.numVariables());
  for (int k = 0; k < nnz; ++k) J(rows[k], cols[k]) += values[k];
  for (int i = 0; i < problem.numVariables(); ++i) {
    const double h = 1e-6;
    std::vector<double> up = u, um = u, gp(m), gm(m);
    up[i] += h;
    um[i] -= h;
    problem.constraints(up, gp);
    problem.constraints(um, gm);
    for (int r = 0; r < m; ++r)
      EXPECT_NEAR(J(r, i), (gp[r] - gm[r]) / (2 * h), 1e-6) << "row " << r << " column " << i;
  }
}

TEST_F(GbspCoreTest, SeedRunsStraightTowardThePointAboveTheTag) {
  const int T = 5;
  const JointVector max_step = JointVector::Constant(0.25);
  const std::vector<double> u =
      straightLineSeed(robot_, snapshot_.q, scene_.tag_p_W, T, 0.35, 0.06, max_step);
  const HorizonProblem problem(setup(T));
  const auto path = problem.jointPath(u);
  const geometry::Vec3 goal = scene_.tag_p_W + geometry::Vec3(0, 0, 0.35);
  const geometry::Vec3 start = robot_.cameraPose(snapshot_.q).translation();
  double previous = (start - goal).norm();
  JointVector q_prev = snapshot_.q;
  for (int t = 0; t < T; ++t) {
    const geometry::Vec3 cam = robot_.cameraPose(path[t]).translation();
    const double dist = (cam - goal).norm();
    EXPECT_LT(dist, previous) << "step " << t;
    // On the line from the start to the goal (orientation kept, so the camera moves with the tcp).
    const geometry::Vec3 dir = (goal - start).normalized();
    EXPECT_LT(((cam - start) - (cam - start).dot(dir) * dir).norm(), 1e-3) << "step " << t;
    EXPECT_LE(((path[t] - q_prev).cwiseAbs() - max_step).maxCoeff(), 1e-12);
    q_prev = path[t];
    previous = dist;
  }
  // 0.06 m per step, stopping at the goal.
  EXPECT_NEAR((robot_.cameraPose(path[T - 1]).translation() - start).norm(),
              std::min(0.30, (goal - start).norm()), 1e-3);
}

TEST_F(GbspCoreTest, SolverRepairsTheSeedAndBeatsStandingStill) {
  const int T = 5;
  HorizonProblem::Setup s = setup(T);
  s.observation.sigmoid_slope_per_m = 100.0;
  const HorizonProblem problem(s);
  const std::vector<double> seed =
      straightLineSeed(robot_, snapshot_.q, scene_.tag_p_W, T, 0.35, 0.12, s.max_step_rad);
  // The straight line drags the tcp (below the camera) through the wall: Ipopt must repair it.
  ASSERT_GT(problem.maxViolation(seed), 1e-3);
  SolveOptions options;
  options.max_iterations = 60;
  const SolveReport report = solveHorizon(problem, seed, options);
  ASSERT_TRUE(report.feasible) << report.solver_status;
  EXPECT_LE(problem.maxViolation(report.u), 1e-5);
  EXPECT_LT(report.cost, problem.cost(std::vector<double>(seed.size(), 0.0)))
      << report.solver_status;
  // The tag region ends up observed.
  EXPECT_LT(problem.finalTraces(report.u)[0], 0.2 * snapshot_.regions[0].trace());
  EXPECT_NEAR(report.cost, problem.cost(report.u), 1e-9 * std::abs(report.cost));
  EXPECT_GT(report.iterations, 0);
}

TEST_F(GbspCoreTest, PastDeadlineStopsWithTheBestFeasiblePointSoFar) {
  const int T = 4;
  const HorizonProblem problem(setup(T));
  const std::vector<double> start = randomU(T, 0.02, 9);
  ASSERT_LE(problem.maxViolation(start), 1e-9);
  SolveOptions options;
  options.deadline = std::chrono::steady_clock::now();
  const SolveReport report = solveHorizon(problem, start, options);
  EXPECT_EQ(report.status, SolveStatus::kTimeBudget);
  ASSERT_TRUE(report.feasible);
  EXPECT_LE(problem.maxViolation(report.u), 1e-5);
  std::atomic<bool> cancel{true};
  options.deadline = std::chrono::steady_clock::time_point::max();
  options.cancel = &cancel;
  EXPECT_EQ(solveHorizon(problem, start, options).status, SolveStatus::kCanceled);
}

}  // namespace
}  // namespace rfgrasp::gbsp
