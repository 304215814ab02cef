#include "plugins/gbsp_core/gbsp_core.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace rfgrasp::gbsp {

namespace {

constexpr double kInf = 1e19;  // Ipopt's default "no bound"
constexpr double kFeasibilityTol = 1e-5;

using Jac6 = Eigen::Matrix<double, 6, kArmDof>;

JointVector stepOf(std::span<const double> u, int t) {
  return Eigen::Map<const JointVector>(u.data() + kArmDof * t);
}

Eigen::Matrix<double, 1, kArmDof> pointRow(const geometry::Vec3& g, const Jac6& J) {
  return g.transpose() * J.topRows<3>();
}

}  // namespace

void readCommonParams(config::MapReader& r, GbspParams& p) {
  p.horizon = r.integer("horizon", p.horizon, config::inRange(1, 10));
  p.alpha = r.number("alpha", p.alpha, config::nonNegative());
  p.sigma_obs_m = r.number("sigma_obs_m", p.sigma_obs_m, config::positive());
  p.sigmoid_slope_per_m =
      r.number("sigmoid_slope_per_m", p.sigmoid_slope_per_m, config::inRange(0.1, 1e4));
  p.velocity_fraction =
      r.number("velocity_fraction", p.velocity_fraction, config::inRange(0.01, 1.0));
  p.clearance_margin_m =
      r.number("clearance_margin_m", p.clearance_margin_m, config::inRange(0.0, 0.5));
  p.table_margin_m = r.number("table_margin_m", p.table_margin_m, config::inRange(0.0, 0.5));
  p.workspace_margin_m =
      r.number("workspace_margin_m", p.workspace_margin_m, config::inRange(0.0, 1.0));
  p.z_max_m = r.number("z_max_m", p.z_max_m, config::positive());
  p.seed_standoff_m = r.number("seed_standoff_m", p.seed_standoff_m, config::inRange(0.1, 1.5));
  p.seed_step_m = r.number("seed_step_m", p.seed_step_m, config::inRange(0.005, 1.0));
  p.max_iterations = r.integer("max_iterations", p.max_iterations, config::inRange(1, 10000));
  p.tolerance = r.number("tolerance", p.tolerance, config::inRange(1e-12, 1.0));
  p.time_budget_s = r.number("time_budget_s", p.time_budget_s, config::positive());
  p.min_improvement = r.number("min_improvement", p.min_improvement, config::inRange(0.0, 1.0));
}

double signedDistanceWithGradient(const belief::Frustum& f, const geometry::Vec3& x_C, double r_hit,
                                  geometry::Vec3* gradient_C) {
  // The six half-spaces of belief::frustumSignedDistance as n · x_C + c (same arithmetic).
  const double kl = std::sqrt(1.0 + f.tan_left * f.tan_left);
  const double kr = std::sqrt(1.0 + f.tan_right * f.tan_right);
  const double kt = std::sqrt(1.0 + f.tan_top * f.tan_top);
  const double kb = std::sqrt(1.0 + f.tan_bottom * f.tan_bottom);
  const double x = x_C.x(), y = x_C.y(), z = x_C.z();
  const std::array<double, 6> value = {-(x + f.tan_left * z) / kl,
                                       (x - f.tan_right * z) / kr,
                                       -(y + f.tan_top * z) / kt,
                                       (y - f.tan_bottom * z) / kb,
                                       f.near_m - z,
                                       z - f.far_m};
  const std::array<geometry::Vec3, 6> normal = {geometry::Vec3(-1.0, 0.0, -f.tan_left) / kl,
                                                geometry::Vec3(1.0, 0.0, -f.tan_right) / kr,
                                                geometry::Vec3(0.0, -1.0, -f.tan_top) / kt,
                                                geometry::Vec3(0.0, 1.0, -f.tan_bottom) / kb,
                                                geometry::Vec3(0.0, 0.0, -1.0),
                                                geometry::Vec3(0.0, 0.0, 1.0)};
  int best = 0;
  for (int i = 1; i < 6; ++i)
    if (value[i] > value[best]) best = i;
  double sd = value[best];
  geometry::Vec3 g = normal[best];
  if (std::isfinite(r_hit)) {
    const double range = x_C.norm();
    if (range - r_hit > sd) {
      sd = range - r_hit;
      g = range > 1e-12 ? geometry::Vec3(x_C / range) : geometry::Vec3::Zero();
    }
  }
  if (gradient_C != nullptr) *gradient_C = g;
  return sd;
}

HorizonProblem::HorizonProblem(Setup setup) : setup_(std::move(setup)) {
  RFGRASP_CHECK(setup_.robot != nullptr && setup_.snapshot != nullptr, "problem needs inputs");
  RFGRASP_CHECK(setup_.horizon >= 1, "horizon >= 1");
  RFGRASP_CHECK(static_cast<int>(setup_.beta.size()) == setup_.horizon, "one beta row per step");
  for (const auto& row : setup_.beta)
    RFGRASP_CHECK(row.size() == setup_.snapshot->regions.size(), "one beta per region");
  camera_F_ = setup_.robot->flangeToCamera().translation();
}

std::vector<JointVector> HorizonProblem::jointPath(std::span<const double> u) const {
  std::vector<JointVector> path;
  path.reserve(setup_.horizon);
  JointVector q = setup_.snapshot->q;
  for (int t = 0; t < setup_.horizon; ++t) {
    q += stepOf(u, t);
    path.push_back(q);
  }
  return path;
}

double HorizonProblem::cost(std::span<const double> u, std::span<double> gradient) const {
  RFGRASP_CHECK(static_cast<int>(u.size()) == numVariables(), "u size");
  const bool want_grad = !gradient.empty();
  const int T = setup_.horizon;
  const auto& s = *setup_.snapshot;
  const std::size_t M = s.regions.size();
  const double a = setup_.observation.sigmoid_slope_per_m;
  const double r = setup_.observation.sigma_obs_m * setup_.observation.sigma_obs_m;
  const double q_noise = setup_.observation.process_noise_m2;

  double total = 0.0;
  for (int t = 0; t < T; ++t) total += setup_.alpha * stepOf(u, t).squaredNorm();

  // Gates δ_t^m and dδ_t^m/dq_t at each waypoint.
  const std::vector<JointVector> path = jointPath(u);
  std::vector<double> delta(M * T);
  std::vector<Eigen::Matrix<double, 1, kArmDof>> ddelta_dq(want_grad ? M * T : 0);
  for (int t = 0; t < T; ++t) {
    const geometry::Pose T_W_C = setup_.robot->cameraPose(path[t]);
    const geometry::Mat3 R = T_W_C.linear();
    const geometry::Vec3 o = T_W_C.translation();
    Jac6 J;
    if (want_grad) J = setup_.robot->jacobianAt(path[t], camera_F_);
    for (std::size_t m = 0; m < M; ++m) {
      const geometry::Vec3 d = s.regions[m].mean_W - o;
      const double range = d.norm();
      double r_hit = belief::OcclusionQuery::kNoHit;
      if (s.occlusion && range > 1e-9)
        r_hit =
            s.occlusion->firstOccupiedRange(o, d / range, std::min(range, setup_.frustum.far_m));
      geometry::Vec3 g_C;
      const double sd = signedDistanceWithGradient(setup_.frustum, R.transpose() * d, r_hit, &g_C);
      const double dl = belief::visibilityGate(sd, a);
      delta[m * T + t] = dl;
      if (want_grad) {
        // dx_C/dq = −Rᵀ (J_v − [d]× J_ω), so dsd/dq = −g_Wᵀ J_v + (g_W × d)ᵀ J_ω.
        const geometry::Vec3 g_W = R * g_C;
        const Eigen::Matrix<double, 1, kArmDof> dsd_dq =
            -g_W.transpose() * J.topRows<3>() + g_W.cross(d).transpose() * J.bottomRows<3>();
        ddelta_dq[m * T + t] = (-a * dl * (1.0 - dl)) * dsd_dq;
      }
    }
  }

  // EKF recursion per region, differentiated forward in δ_1..δ_T.
  std::vector<Eigen::Matrix<double, 1, kArmDof>> dcost_dq(
      want_grad ? T : 0, Eigen::Matrix<double, 1, kArmDof>::Zero());
  std::vector<geometry::Mat3> dSigma(want_grad ? T : 0);
  std::vector<double> dcost_ddelta(want_grad ? T : 0);
  for (std::size_t m = 0; m < M; ++m) {
    geometry::Mat3 Sigma = s.regions[m].Sigma;
    if (want_grad) std::fill(dcost_ddelta.begin(), dcost_ddelta.end(), 0.0);
    for (int t = 0; t < T; ++t) {
      geometry::Mat3 P = Sigma;
      P.diagonal().array() += q_noise;
      geometry::Mat3 S = P;
      S.diagonal().array() += r;
      const auto ldlt = S.ldlt();
      const geometry::Mat3 A = ldlt.solve(P);  // S⁻¹ P
      const geometry::Mat3 KSigma = P * A;
      const double dl = delta[m * T + t];
      const geometry::Mat3 post = P - dl * KSigma;
      Sigma = 0.5 * (post + post.transpose());
      const double beta = setup_.beta[t][m];
      total += beta * Sigma.trace();
      if (want_grad) {
        for (int k = 0; k < t; ++k) {
          const geometry::Mat3& dP = dSigma[k];
          const geometry::Mat3 dK = dP * A + A.transpose() * dP - A.transpose() * dP * A;
          const geometry::Mat3 dpost = dP - dl * dK;
          dSigma[k] = 0.5 * (dpost + dpost.transpose());
        }
        dSigma[t] = -0.5 * (KSigma + KSigma.transpose());
        for (int k = 0; k <= t; ++k) dcost_ddelta[k] += beta * dSigma[k].trace();
      }
    }
    if (want_grad)
      for (int t = 0; t < T; ++t) dcost_dq[t] += dcost_ddelta[t] * ddelta_dq[m * T + t];
  }

  if (want_grad) {
    RFGRASP_CHECK(static_cast<int>(gradient.size()) == numVariables(), "gradient size");
    // q_{t+1} depends on u_0..u_t: dcost/du_j = 2α u_j + Σ_{t ≥ j} dcost/dq_{t+1}.
    Eigen::Matrix<double, 1, kArmDof> suffix = Eigen::Matrix<double, 1, kArmDof>::Zero();
    for (int j = T - 1; j >= 0; --j) {
      suffix += dcost_dq[j];
      const JointVector uj = stepOf(u, j);
      for (int i = 0; i < kArmDof; ++i)
        gradient[kArmDof * j + i] = 2.0 * setup_.alpha * uj[i] + suffix[i];
    }
  }
  return total;
}

int HorizonProblem::jacobianNonzeros() const {
  const int T = setup_.horizon;
  // Joint rows: one entry per earlier step; point rows: dense over earlier steps.
  return (kArmDof + 8 * kArmDof) * T * (T + 1) / 2;
}

void HorizonProblem::jacobianStructure(std::span<int> rows, std::span<int> cols) const {
  int n = 0;
  for (int t = 0; t < setup_.horizon; ++t) {
    const int row0 = kRowsPerStep * t;
    for (int i = 0; i < kArmDof; ++i)
      for (int j = 0; j <= t; ++j) {
        rows[n] = row0 + i;
        cols[n] = kArmDof * j + i;
        ++n;
      }
    for (int rrow = kArmDof; rrow < kRowsPerStep; ++rrow)
      for (int c = 0; c < kArmDof * (t + 1); ++c) {
        rows[n] = row0 + rrow;
        cols[n] = c;
        ++n;
      }
  }
  RFGRASP_CHECK(n == jacobianNonzeros(), "jacobian structure count");
}

void HorizonProblem::constraints(std::span<const double> u, std::span<double> g,
                                 std::span<double> jac) const {
  const auto& s = *setup_.snapshot;
  const std::vector<JointVector> path = jointPath(u);
  const bool want_jac = !jac.empty();
  int n = 0;
  for (int t = 0; t < setup_.horizon; ++t) {
    const JointVector& q = path[t];
    double* gt = g.data() + kRowsPerStep * t;
    for (int i = 0; i < kArmDof; ++i) gt[i] = q[i];
    const geometry::Vec3 cam = setup_.robot->cameraPose(q).translation();
    const geometry::Vec3 tcp = setup_.robot->tcpPose(q).translation();
    geometry::Vec3 g_cam, g_tcp;
    gt[6] = s.clearance->distance(cam, &g_cam);
    gt[7] = cam.x();
    gt[8] = cam.y();
    gt[9] = cam.z();
    gt[10] = s.clearance->distance(tcp, &g_tcp);
    gt[11] = tcp.x();
    gt[12] = tcp.y();
    gt[13] = tcp.z();
    if (!want_jac) continue;
    const Jac6 Jc = setup_.robot->jacobianAt(q, camera_F_);
    const Jac6 Je = setup_.robot->jacobian(q);
    Eigen::Matrix<double, 8, kArmDof> block;
    block.row(0) = pointRow(g_cam, Jc);
    block.middleRows<3>(1) = Jc.topRows<3>();
    block.row(4) = pointRow(g_tcp, Je);
    block.middleRows<3>(5) = Je.topRows<3>();
    for (int i = 0; i < kArmDof; ++i)
      for (int j = 0; j <= t; ++j) jac[n++] = 1.0;
    for (int rrow = 0; rrow < 8; ++rrow)
      for (int j = 0; j <= t; ++j)
        for (int c = 0; c < kArmDof; ++c) jac[n++] = block(rrow, c);
  }
}

void HorizonProblem::constraintBounds(std::span<double> lower, std::span<double> upper) const {
  const auto& s = *setup_.snapshot;
  const auto& lim = setup_.robot->limits();
  const double wm = setup_.workspace_margin_m;
  for (int t = 0; t < setup_.horizon; ++t) {
    double* lo = lower.data() + kRowsPerStep * t;
    double* hi = upper.data() + kRowsPerStep * t;
    for (int i = 0; i < kArmDof; ++i) {
      lo[i] = lim.lower_rad[i];
      hi[i] = lim.upper_rad[i];
    }
    for (int p = 0; p < 2; ++p) {
      double* l = lo + 6 + 4 * p;
      double* h = hi + 6 + 4 * p;
      l[0] = setup_.clearance_margin_m;
      h[0] = kInf;
      l[1] = s.workspace_W.min.x() - wm;
      h[1] = s.workspace_W.max.x() + wm;
      l[2] = s.workspace_W.min.y() - wm;
      h[2] = s.workspace_W.max.y() + wm;
      l[3] = s.table_height_m + setup_.table_margin_m;
      h[3] = setup_.z_max_m;
    }
  }
}

void HorizonProblem::variableBounds(std::span<double> lower, std::span<double> upper) const {
  for (int t = 0; t < setup_.horizon; ++t)
    for (int i = 0; i < kArmDof; ++i) {
      lower[kArmDof * t + i] = -setup_.max_step_rad[i];
      upper[kArmDof * t + i] = setup_.max_step_rad[i];
    }
}

double HorizonProblem::maxViolation(std::span<const double> u) const {
  std::vector<double> lo(numVariables()), hi(numVariables());
  variableBounds(lo, hi);
  double worst = 0.0;
  for (int i = 0; i < numVariables(); ++i) worst = std::max({worst, lo[i] - u[i], u[i] - hi[i]});
  std::vector<double> g(numConstraints()), gl(numConstraints()), gu(numConstraints());
  constraints(u, g);
  constraintBounds(gl, gu);
  for (int i = 0; i < numConstraints(); ++i) worst = std::max({worst, gl[i] - g[i], g[i] - gu[i]});
  return worst;
}

std::vector<double> HorizonProblem::finalTraces(std::span<const double> u) const {
  const auto& s = *setup_.snapshot;
  std::vector<belief::GaussianRegion> regions = s.regions;
  for (const JointVector& q : jointPath(u))
    regions = belief::observeRegions(regions, setup_.robot->cameraPose(q), setup_.frustum,
                                     setup_.observation, s.occlusion.get());
  std::vector<double> traces;
  for (const auto& r : regions) traces.push_back(r.trace());
  return traces;
}

std::vector<double> straightLineSeed(const robot::RobotModel& robot, const JointVector& q0,
                                     const geometry::Vec3& target_W, int horizon, double standoff_m,
                                     double step_m, const JointVector& max_step_rad) {
  std::vector<double> u(kArmDof * horizon, 0.0);
  const geometry::Pose tcp0 = robot.tcpPose(q0);
  const geometry::Vec3 cam0 = robot.cameraPose(q0).translation();
  // The tcp pose that puts the camera standoff_m above the target, orientation kept.
  const geometry::Vec3 goal =
      target_W + geometry::Vec3(0.0, 0.0, standoff_m) + (tcp0.translation() - cam0);
  const geometry::Vec3 d = goal - tcp0.translation();
  const double length = d.norm();
  if (length < 1e-9) return u;
  const double step = std::min(step_m, length / horizon);
  const auto& lim = robot.limits();
  JointVector q = q0;
  for (int t = 0; t < horizon; ++t) {
    geometry::Pose target = tcp0;
    target.translation() = tcp0.translation() + std::min(length, (t + 1) * step) * d / length;
    auto ik = robot.inverseKinematicsNearest(target, q);
    JointVector next = ik ? *ik : q;
    JointVector du = (next - q).cwiseMax(-max_step_rad).cwiseMin(max_step_rad);
    next = (q + du).cwiseMax(lim.lower_rad).cwiseMin(lim.upper_rad);
    du = next - q;
    for (int i = 0; i < kArmDof; ++i) u[kArmDof * t + i] = du[i];
    q = next;
  }
  return u;
}

// --- GbspPlanner -----------------------------------------------------------------------------

Expected<void> GbspPlanner::configure(const plugin::PlannerContext& context,
                                      const std::string& params_yaml) {
  std::lock_guard lock(mutex_);
  configured_ = false;
  if (!context.robot)
    return fail(ErrorCode::kInvalidArgument, "planner context has no robot model");
  if (!(context.step_duration_s > 0.0) || !std::isfinite(context.step_duration_s))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("planner context: step_duration_s must be > 0 (got {})",
                            context.step_duration_s));
  auto doc = config::parseYaml(params_yaml.empty() ? std::string("{}") : params_yaml, "params");
  if (!doc) return std::unexpected(doc.error());
  config::ErrorSink sink("params");
  config::MapReader reader(sink, *doc, "");
  GbspParams p = params_;
  readCommonParams(reader, p);
  readParams(reader);
  reader.finish();
  if (sink.error) return std::unexpected(*sink.error);
  belief::ObservationModel model = depthBehindOccluderModel();
  model.sigma_obs_m = p.sigma_obs_m;
  model.sigmoid_slope_per_m = p.sigmoid_slope_per_m;
  if (auto ok = model.validate(); !ok) return std::unexpected(ok.error().withContext("params"));
  params_ = p;
  context_ = context;
  last_u_.clear();
  last_path_.clear();
  configured_ = true;
  return {};
}

namespace {

plugin::PlanResult refuse(plugin::PlanOutcome outcome, std::string message) {
  plugin::PlanResult r;
  r.outcome = outcome;
  r.message = std::move(message);
  return r;
}

/// Projects u onto the step bounds and the path onto the joint limits (Ipopt may leave both by
/// its bound relaxation, ~1e-8).
std::vector<double> project(const HorizonProblem& problem, std::span<const double> u) {
  const auto& setup = problem.setup();
  const auto& lim = setup.robot->limits();
  std::vector<double> out(u.begin(), u.end());
  JointVector q = setup.snapshot->q;
  for (int t = 0; t < setup.horizon; ++t) {
    JointVector du = stepOf(u, t).cwiseMax(-setup.max_step_rad).cwiseMin(setup.max_step_rad);
    const JointVector next = (q + du).cwiseMax(lim.lower_rad).cwiseMin(lim.upper_rad);
    du = next - q;
    for (int i = 0; i < kArmDof; ++i) out[kArmDof * t + i] = du[i];
    q = next;
  }
  return out;
}

}  // namespace

plugin::PlanResult GbspPlanner::plan(const plugin::PlanRequest& request) {
  std::lock_guard lock(mutex_);
  return planLocked(request, /*use_warm_start=*/true);
}

plugin::PlanResult GbspPlanner::planLocked(const plugin::PlanRequest& request,
                                           bool use_warm_start) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  auto finish = [&](plugin::PlanResult r) {
    r.solve_time_s = std::chrono::duration<double>(clock::now() - t_start).count();
    return r;
  };
  if (!configured_)
    return finish(refuse(plugin::PlanOutcome::kInfeasible, "planner is not configured"));
  if (request.snapshot == nullptr)
    return finish(refuse(plugin::PlanOutcome::kInfeasible, "plan request has no snapshot"));
  const belief::WorldSnapshot& s = *request.snapshot;
  if (auto ok = s.validate(); !ok)
    return finish(refuse(plugin::PlanOutcome::kInfeasible, ok.error().message));
  if (request.cancel != nullptr && request.cancel->load())
    return finish(refuse(plugin::PlanOutcome::kCanceled, "canceled before planning"));

  // Termination first (paper Eq. 2, or the baseline's colour rule).
  if (const plugin::Termination why = termination(request); why != plugin::Termination::kNone) {
    plugin::PlanResult r;
    r.outcome = plugin::PlanOutcome::kTerminated;
    r.termination = why;
    const auto* tag_region = s.tagRegion();
    r.message = fmt::format("{}: tr(Sigma^1) = {}, visible fraction = {}, colour pixels = {}",
                            plugin::toString(why),
                            tag_region ? fmt::format("{:.5f}", tag_region->trace()) : "n/a",
                            s.tag_visible_fraction, request.target_color_pixels);
    return finish(r);
  }
  if (s.regions.empty())
    return finish(refuse(plugin::PlanOutcome::kNoProgress, "no occluded region to explore"));

  const robot::RobotModel& robot = *context_.robot;
  if (auto ok = robot.checkLimits(s.q); !ok)
    return finish(refuse(plugin::PlanOutcome::kInfeasible,
                         "start outside joint limits: " + ok.error().message));
  auto frustum = belief::Frustum::fromIntrinsics(s.intrinsics, s.camera_far_m);
  if (!frustum) return finish(refuse(plugin::PlanOutcome::kInfeasible, frustum.error().message));

  HorizonProblem::Setup setup;
  setup.robot = &robot;
  setup.snapshot = &s;
  setup.frustum = *frustum;
  setup.observation.sigma_obs_m = params_.sigma_obs_m;
  setup.observation.sigmoid_slope_per_m = params_.sigmoid_slope_per_m;
  setup.horizon = params_.horizon;
  setup.alpha = params_.alpha;
  for (int t = 1; t <= params_.horizon; ++t)
    setup.beta.push_back(weights(s, request.episode_step + static_cast<double>(t)));
  setup.max_step_rad =
      params_.velocity_fraction * context_.step_duration_s * robot.limits().velocity_rad_s;
  setup.clearance_margin_m = params_.clearance_margin_m;
  setup.table_margin_m = params_.table_margin_m;
  setup.workspace_margin_m = params_.workspace_margin_m;
  setup.z_max_m = params_.z_max_m;
  const HorizonProblem problem(setup);
  const int n = problem.numVariables();

  // Candidates: standing still, the seed, and the previous plan shifted to where the arm is.
  const std::vector<double> hold(n, 0.0);
  const double hold_cost = problem.cost(hold);
  const bool hold_feasible = problem.maxViolation(hold) <= kFeasibilityTol;
  struct Candidate {
    std::string name;
    std::vector<double> u;
    double cost;
    double violation;
  };
  std::vector<Candidate> candidates;
  auto add = [&](std::string name, std::vector<double> u) {
    const double c = problem.cost(u);
    const double v = problem.maxViolation(u);
    candidates.push_back({std::move(name), std::move(u), c, v});
  };
  const std::optional<geometry::Vec3> target = seedTarget(s);
  if (target)
    add("seed", straightLineSeed(robot, s.q, *target, params_.horizon, params_.seed_standoff_m,
                                 params_.seed_step_m, setup.max_step_rad));
  if (use_warm_start && !last_path_.empty() && (s.q - last_q0_).cwiseAbs().maxCoeff() > 1e-6) {
    for (std::size_t k = 0; k < last_path_.size(); ++k) {
      if ((s.q - last_path_[k]).cwiseAbs().maxCoeff() > 1e-3) continue;
      std::vector<double> warm(n, 0.0);
      const int shift = static_cast<int>(k) + 1;
      const int T_prev = static_cast<int>(last_u_.size()) / kArmDof;
      for (int t = 0; t + shift < T_prev && t < params_.horizon; ++t)
        for (int i = 0; i < kArmDof; ++i)
          warm[kArmDof * t + i] = last_u_[kArmDof * (t + shift) + i];
      add("warm start", std::move(warm));
      break;
    }
  }
  if (candidates.empty()) add("hold", hold);
  const Candidate* start = &candidates.front();
  for (const auto& c : candidates) {
    const bool c_ok = c.violation <= kFeasibilityTol;
    const bool s_ok = start->violation <= kFeasibilityTol;
    if ((c_ok && !s_ok) ||
        (c_ok == s_ok && (c_ok ? c.cost < start->cost : c.violation < start->violation)))
      start = &c;
  }

  SolveOptions options;
  options.max_iterations = params_.max_iterations;
  options.tolerance = params_.tolerance;
  const double budget_s = std::min(params_.time_budget_s, request.time_budget_s);
  options.deadline = t_start + std::chrono::duration_cast<clock::duration>(
                                   std::chrono::duration<double>(std::max(0.0, budget_s)));
  options.cancel = request.cancel;
  const SolveReport report = solveHorizon(problem, start->u, options);

  plugin::PlanResult r;
  r.iterations = report.iterations;
  std::vector<double> u;
  if (!report.u.empty()) u = project(problem, report.u);
  const bool feasible = !u.empty() && problem.maxViolation(u) <= kFeasibilityTol;
  if (feasible) r.cost = problem.cost(u);
  const std::string detail =
      fmt::format("ipopt {} after {} iterations; start '{}' cost {:.6g}, hold-still cost {:.6g}",
                  report.solver_status, report.iterations, start->name, start->cost, hold_cost);
  auto fillWaypoints = [&] {
    r.waypoints = problem.jointPath(u);
    r.waypoints.push_back(r.waypoints.back());  // u_T = 0
  };
  switch (report.status) {
    case SolveStatus::kCanceled:
      r.outcome = plugin::PlanOutcome::kCanceled;
      r.message = "canceled during optimisation; " + detail;
      return finish(r);
    case SolveStatus::kTimeBudget:
      r.outcome = plugin::PlanOutcome::kTimeBudgetExceeded;
      r.message = fmt::format("time budget {} s exceeded; {}", budget_s, detail);
      if (feasible) fillWaypoints();
      return finish(r);
    default:
      break;
  }
  if (!feasible) {
    r.outcome = plugin::PlanOutcome::kInfeasible;
    r.message = "no trajectory satisfies the constraints; " + detail;
    return finish(r);
  }
  if (hold_feasible && r.cost > hold_cost - params_.min_improvement * std::abs(hold_cost)) {
    r.outcome = plugin::PlanOutcome::kNoProgress;
    r.message =
        fmt::format("optimised cost {:.6g} does not improve on standing still; {}", r.cost, detail);
    return finish(r);
  }
  r.outcome = plugin::PlanOutcome::kStep;
  fillWaypoints();
  r.message = fmt::format("cost {:.6g}; {}", r.cost, detail);
  if (use_warm_start) {
    last_q0_ = s.q;
    last_u_ = u;
    last_path_ = problem.jointPath(u);
  }
  return finish(r);
}

Expected<void> GbspPlanner::checkCannedPlan(const plugin::PlanRequest& request, int checked_region,
                                            double max_ratio) {
  std::lock_guard lock(mutex_);
  if (!configured_)
    return fail(ErrorCode::kFailedPrecondition, "configure the planner before its self-test");
  const plugin::PlanResult r = planLocked(request, /*use_warm_start=*/false);
  if (r.outcome != plugin::PlanOutcome::kStep)
    return fail(ErrorCode::kInternal, fmt::format("self-test: canned problem gave outcome {} ({})",
                                                  plugin::toString(r.outcome), r.message));
  const auto& s = *request.snapshot;
  const auto& lim = context_.robot->limits();
  const JointVector max_step = context_.step_duration_s * lim.velocity_rad_s;
  if (r.waypoints.size() != static_cast<std::size_t>(params_.horizon) + 1 ||
      r.waypoints.back() != r.waypoints[r.waypoints.size() - 2])
    return fail(ErrorCode::kInternal, "self-test: the plan does not end with u_T = 0");
  JointVector prev = s.q;
  for (const auto& q : r.waypoints) {
    if (!context_.robot->checkLimits(q) || ((q - prev).cwiseAbs() - max_step).maxCoeff() > 1e-9)
      return fail(ErrorCode::kInternal, "self-test: the plan leaves the joint or velocity limits");
    prev = q;
  }
  // Independent check through core/belief: the region's covariance after the plan's views
  // against the same number of views from where the arm stands.
  auto frustum = belief::Frustum::fromIntrinsics(s.intrinsics, s.camera_far_m);
  if (!frustum) return std::unexpected(frustum.error());
  belief::ObservationModel model = depthBehindOccluderModel();
  model.sigma_obs_m = params_.sigma_obs_m;
  model.sigmoid_slope_per_m = params_.sigmoid_slope_per_m;
  belief::GaussianRegion planned = s.regions.at(checked_region);
  belief::GaussianRegion still = planned;
  for (std::size_t t = 0; t + 1 < r.waypoints.size(); ++t) {
    planned.Sigma = belief::observeRegion(planned, context_.robot->cameraPose(r.waypoints[t]),
                                          *frustum, model, s.occlusion.get())
                        .Sigma;
    still.Sigma = belief::observeRegion(still, s.T_W_C, *frustum, model, s.occlusion.get()).Sigma;
  }
  const double ratio = planned.trace() / still.trace();
  if (!(ratio <= max_ratio))
    return fail(ErrorCode::kInternal,
                fmt::format("self-test: region {} trace after the plan is {:.3g} of standing "
                            "still's (expected at most {:.3g})",
                            checked_region + 1, ratio, max_ratio));
  return {};
}

}  // namespace rfgrasp::gbsp
