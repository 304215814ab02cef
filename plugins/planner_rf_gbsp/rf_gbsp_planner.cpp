// planner_rf_gbsp: RF-Grasp's RF-visual servoing planner (paper §IV). GBSP with the RF bias:
// the tag's region (region 1) weighs far more than the others and its weight grows over the
// episode, the seed runs straight toward the RFID location, and paper Eq. 2 stops servoing.
#include <fmt/format.h>

#include "plugins/gbsp_core/gbsp_core.hpp"
#include "plugins/sdk/plugin_abi.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::gbsp {
namespace {

class RfGbspPlanner final : public GbspPlanner {
 public:
  Expected<void> selfTest() override {
    if (!context().robot)
      return fail(ErrorCode::kFailedPrecondition, "configure the planner before its self-test");
    const robot::RobotModel& robot = *context().robot;
    namespace kit = plugin::testing;
    // 1. A tag hidden behind a wall: the plan must bring region 1 into view.
    const kit::OccludedTagScene hidden = kit::occludedTagScene(robot);
    const belief::WorldSnapshot s = kit::makeSnapshot(robot, kit::homeJointState(), hidden.world,
                                                      hidden.regions, hidden.tag_p_W);
    plugin::PlanRequest request;
    request.snapshot = &s;
    request.time_budget_s = 2.0;
    if (auto ok = checkCannedPlan(request, /*checked_region=*/0, /*max_ratio=*/0.5); !ok) return ok;
    // 2. The tag in plain view: paper Eq. 2 must stop servoing.
    const kit::OccludedTagScene open = kit::visibleTagScene(robot);
    const belief::WorldSnapshot v =
        kit::makeSnapshot(robot, kit::homeJointState(), open.world, open.regions, open.tag_p_W);
    request.snapshot = &v;
    const plugin::PlanResult r = plan(request);
    if (r.outcome != plugin::PlanOutcome::kTerminated ||
        r.termination != plugin::Termination::kTagVisible)
      return fail(
          ErrorCode::kInternal,
          fmt::format("self-test: a visible tag gave {} / {} instead of terminated / "
                      "tag_visible ({})",
                      plugin::toString(r.outcome), plugin::toString(r.termination), r.message));
    return {};
  }

 protected:
  void readParams(config::MapReader& r) override {
    beta_tag_start_ = r.number("beta_tag_start", beta_tag_start_, config::nonNegative());
    beta_tag_end_ = r.number("beta_tag_end", beta_tag_end_, config::nonNegative());
    beta_tag_ramp_steps_ =
        r.number("beta_tag_ramp_steps", beta_tag_ramp_steps_, config::inRange(0.0, 1e6));
    beta_other_ = r.number("beta_other", beta_other_, config::nonNegative());
    rho_sigma_ = r.number("rho_sigma_m2", rho_sigma_, config::nonNegative());
    rho_visible_ = r.number("rho_visible", rho_visible_, config::inRange(0.0, 1.0));
  }

  plugin::Termination termination(const plugin::PlanRequest& request) const override {
    const belief::WorldSnapshot& s = *request.snapshot;
    const belief::GaussianRegion* region = s.tagRegion();
    if (region == nullptr) return plugin::Termination::kNone;
    if (region->trace() < rho_sigma_) return plugin::Termination::kCovarianceConverged;
    if (s.tag_visible_fraction > rho_visible_) return plugin::Termination::kTagVisible;
    return plugin::Termination::kNone;
  }

  /// β^1(k) ramps linearly from beta_tag_start to beta_tag_end over beta_tag_ramp_steps
  /// replans; every other region gets beta_other. Without an RF estimate all get beta_other.
  std::vector<double> weights(const belief::WorldSnapshot& s, double k) const override {
    std::vector<double> w(s.regions.size(), beta_other_);
    if (s.tagRegion() != nullptr) {
      const double ramp =
          beta_tag_ramp_steps_ > 0.0 ? std::min(1.0, k / beta_tag_ramp_steps_) : 1.0;
      w[0] = beta_tag_start_ + (beta_tag_end_ - beta_tag_start_) * ramp;
    }
    return w;
  }

  /// The RF seed: toward the RFID location. Without an estimate, toward the largest region.
  std::optional<geometry::Vec3> seedTarget(const belief::WorldSnapshot& s) const override {
    if (s.tag.seen) return s.tag.p_W;
    if (s.regions.empty()) return std::nullopt;
    return s.regions.front().mean_W;  // clusters come by decreasing size without a tag
  }

 private:
  double beta_tag_start_ = 1000.0;
  double beta_tag_end_ = 5000.0;
  double beta_tag_ramp_steps_ = 10.0;
  double beta_other_ = 100.0;
  double rho_sigma_ = 0.005;
  double rho_visible_ = 0.1;
};

}  // namespace
}  // namespace rfgrasp::gbsp

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_PLANNER, rfgrasp::gbsp::RfGbspPlanner,
                      rfgrasp::plugin::Planner, "planner_rf_gbsp", "1.0.0")
