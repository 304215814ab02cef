// Ipopt behind solveHorizon: the only file that sees Ipopt's headers.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>

#include "plugins/gbsp_core/gbsp_core.hpp"

namespace rfgrasp::gbsp {

namespace {

constexpr double kFeasibilityTol = 1e-5;

const char* statusName(Ipopt::SolverReturn status) {
  switch (status) {
    case Ipopt::SUCCESS:
      return "success";
    case Ipopt::MAXITER_EXCEEDED:
      return "maxiter_exceeded";
    case Ipopt::CPUTIME_EXCEEDED:
      return "cputime_exceeded";
    case Ipopt::STOP_AT_TINY_STEP:
      return "stop_at_tiny_step";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "stop_at_acceptable_point";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "local_infeasibility";
    case Ipopt::USER_REQUESTED_STOP:
      return "user_requested_stop";
    case Ipopt::FEASIBLE_POINT_FOUND:
      return "feasible_point_found";
    case Ipopt::DIVERGING_ITERATES:
      return "diverging_iterates";
    case Ipopt::RESTORATION_FAILURE:
      return "restoration_failure";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "error_in_step_computation";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "invalid_number_detected";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "too_few_degrees_of_freedom";
    case Ipopt::INVALID_OPTION:
      return "invalid_option";
    case Ipopt::OUT_OF_MEMORY:
      return "out_of_memory";
    case Ipopt::INTERNAL_ERROR:
      return "internal_error";
    case Ipopt::UNASSIGNED:
      return "unassigned";
  }
  return "unknown";
}

/// The TNLP adapter. Every evaluation at a new x computes cost, gradient, constraints and
/// Jacobian together (they share the forward kinematics) and remembers the best feasible point
/// seen, which is what a stopped solve returns.
class HorizonTnlp final : public Ipopt::TNLP {
 public:
  HorizonTnlp(const HorizonProblem& problem, std::span<const double> u_start,
              const SolveOptions& options)
      : problem_(problem),
        options_(options),
        start_(u_start.begin(), u_start.end()),
        n_(problem.numVariables()),
        m_(problem.numConstraints()),
        grad_(n_),
        g_(m_),
        jac_(problem.jacobianNonzeros()),
        xl_(n_),
        xu_(n_),
        gl_(m_),
        gu_(m_) {
    problem_.variableBounds(xl_, xu_);
    problem_.constraintBounds(gl_, gu_);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = problem_.jacobianNonzeros();
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    std::copy(xl_.begin(), xl_.end(), x_l);
    std::copy(xu_.begin(), xu_.end(), x_u);
    std::copy(gl_.begin(), gl_.end(), g_l);
    std::copy(gu_.begin(), gu_.end(), g_u);
    return true;
  }

  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    std::copy(start_.begin(), start_.end(), x);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    evaluate(x);
    obj = f_;
    return std::isfinite(f_);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    evaluate(x);
    std::copy(grad_.begin(), grad_.end(), grad);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    evaluate(x);
    std::copy(g_.begin(), g_.end(), g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      const int nnz = problem_.jacobianNonzeros();
      std::vector<int> r(nnz), c(nnz);
      problem_.jacobianStructure(r, c);
      std::copy(r.begin(), r.end(), rows);
      std::copy(c.begin(), c.end(), cols);
      return true;
    }
    evaluate(x);
    std::copy(jac_.begin(), jac_.end(), values);
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (options_.cancel != nullptr && options_.cancel->load()) {
      canceled_ = true;
      return false;
    }
    if (std::chrono::steady_clock::now() >= options_.deadline) {
      timed_out_ = true;
      return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    finalized_ = true;
    if (x != nullptr) evaluate(x);  // counts the final point among the candidates
  }

  SolveReport report() const {
    SolveReport r;
    r.iterations = iterations_;
    r.solver_status = finalized_ ? statusName(status_) : "not_run";
    if (!best_u_.empty()) {
      r.u = best_u_;
      r.cost = best_f_;
      r.feasible = true;
    }
    if (canceled_) {
      r.status = SolveStatus::kCanceled;
    } else if (timed_out_) {
      r.status = SolveStatus::kTimeBudget;
    } else if (!finalized_) {
      r.status = SolveStatus::kError;
    } else {
      switch (status_) {
        case Ipopt::SUCCESS:
        case Ipopt::STOP_AT_ACCEPTABLE_POINT:
          r.status = SolveStatus::kConverged;
          break;
        case Ipopt::LOCAL_INFEASIBILITY:
          r.status = SolveStatus::kInfeasible;
          break;
        case Ipopt::MAXITER_EXCEEDED:
        case Ipopt::CPUTIME_EXCEEDED:
        case Ipopt::STOP_AT_TINY_STEP:
        case Ipopt::FEASIBLE_POINT_FOUND:
        case Ipopt::RESTORATION_FAILURE:
          r.status = SolveStatus::kStopped;
          break;
        default:
          r.status = SolveStatus::kError;
          break;
      }
    }
    return r;
  }

 private:
  void evaluate(const Ipopt::Number* x) {
    if (!x_.empty() && std::memcmp(x_.data(), x, sizeof(double) * n_) == 0) return;
    x_.assign(x, x + n_);
    f_ = problem_.cost(x_, grad_);
    problem_.constraints(x_, g_, jac_);
    double violation = 0.0;
    for (int i = 0; i < n_; ++i) violation = std::max({violation, xl_[i] - x_[i], x_[i] - xu_[i]});
    for (int i = 0; i < m_; ++i) violation = std::max({violation, gl_[i] - g_[i], g_[i] - gu_[i]});
    if (std::isfinite(f_) && violation <= kFeasibilityTol && (best_u_.empty() || f_ < best_f_)) {
      best_u_ = x_;
      best_f_ = f_;
    }
  }

  const HorizonProblem& problem_;
  const SolveOptions& options_;
  std::vector<double> start_;
  int n_, m_;
  std::vector<double> x_;
  double f_ = 0.0;
  std::vector<double> grad_, g_, jac_;
  std::vector<double> xl_, xu_, gl_, gu_;
  std::vector<double> best_u_;
  double best_f_ = std::numeric_limits<double>::infinity();
  int iterations_ = 0;
  bool canceled_ = false;
  bool timed_out_ = false;
  bool finalized_ = false;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
};

// MUMPS (the sequential build Ipopt uses) keeps global state: one solve at a time per process
// image of this library.
std::mutex& solverMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

SolveReport solveHorizon(const HorizonProblem& problem, std::span<const double> u_start,
                         const SolveOptions& options) {
  std::lock_guard lock(solverMutex());
  Ipopt::SmartPtr<HorizonTnlp> tnlp = new HorizonTnlp(problem, u_start, options);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto opts = app->Options();
  opts->SetIntegerValue("print_level", 0);
  opts->SetStringValue("sb", "yes");
  opts->SetStringValue("hessian_approximation", "limited-memory");
  opts->SetIntegerValue("max_iter", options.max_iterations);
  opts->SetNumericValue("tol", options.tolerance);
  opts->SetNumericValue("acceptable_tol", std::max(options.tolerance, 1e-3));
  opts->SetIntegerValue("acceptable_iter", 5);
  opts->SetNumericValue("constr_viol_tol", kFeasibilityTol * 0.1);
  opts->SetStringValue("mu_strategy", "adaptive");
  std::istringstream no_options_file;  // never read an ipopt.opt from the working directory
  if (app->Initialize(no_options_file) != Ipopt::Solve_Succeeded) {
    SolveReport r;
    r.status = SolveStatus::kError;
    r.solver_status = "initialize_failed";
    return r;
  }
  app->OptimizeTNLP(tnlp);
  return tnlp->report();
}

}  // namespace rfgrasp::gbsp
