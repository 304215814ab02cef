// planner_gbsp: the paper's baseline (§VI): the same GBSP without RF. Every region weighs the
// same, the seed heads for the largest occluded region, and exploration stops when the frame
// shows more than target_color_pixels pixels of the target's colour.
#include <fmt/format.h>

#include <algorithm>

#include "plugins/gbsp_core/gbsp_core.hpp"
#include "plugins/sdk/plugin_abi.hpp"
#include "plugins/sdk/testing/box_world.hpp"

namespace rfgrasp::gbsp {
namespace {

class GbspBaselinePlanner final : public GbspPlanner {
 public:
  Expected<void> selfTest() override {
    if (!context().robot)
      return fail(ErrorCode::kFailedPrecondition, "configure the planner before its self-test");
    const robot::RobotModel& robot = *context().robot;
    namespace kit = plugin::testing;
    // 1. Two hidden regions: the plan must explore the largest one (region 2 of the scene).
    const kit::OccludedTagScene hidden = kit::occludedTagScene(robot);
    const belief::WorldSnapshot s = kit::makeSnapshot(robot, kit::homeJointState(), hidden.world,
                                                      hidden.regions, hidden.tag_p_W);
    plugin::PlanRequest request;
    request.snapshot = &s;
    request.time_budget_s = 2.0;
    if (auto ok = checkCannedPlan(request, /*checked_region=*/1, /*max_ratio=*/0.5); !ok) return ok;
    // 2. Enough target-coloured pixels: switch to grasping.
    request.target_color_pixels = color_pixels_ + 1;
    const plugin::PlanResult r = plan(request);
    if (r.outcome != plugin::PlanOutcome::kTerminated ||
        r.termination != plugin::Termination::kTargetColorSeen)
      return fail(ErrorCode::kInternal,
                  fmt::format("self-test: {} target pixels gave {} / {} instead of terminated / "
                              "target_color_seen",
                              request.target_color_pixels, plugin::toString(r.outcome),
                              plugin::toString(r.termination)));
    return {};
  }

 protected:
  void readParams(config::MapReader& r) override {
    beta_ = r.number("beta", beta_, config::nonNegative());
    color_pixels_ = r.integer("target_color_pixels", color_pixels_, config::inRange(0, 1e7));
  }

  plugin::Termination termination(const plugin::PlanRequest& request) const override {
    return request.target_color_pixels > color_pixels_ ? plugin::Termination::kTargetColorSeen
                                                       : plugin::Termination::kNone;
  }

  std::vector<double> weights(const belief::WorldSnapshot& s, double) const override {
    return std::vector<double>(s.regions.size(), beta_);
  }

  /// A generic exploration seed: toward the region with the most occluded voxels.
  std::optional<geometry::Vec3> seedTarget(const belief::WorldSnapshot& s) const override {
    if (s.regions.empty()) return std::nullopt;
    const auto largest = std::max_element(
        s.regions.begin(), s.regions.end(),
        [](const auto& a, const auto& b) { return a.voxel_count < b.voxel_count; });
    return largest->mean_W;
  }

 private:
  double beta_ = 1000.0;
  int color_pixels_ = 100;
};

}  // namespace
}  // namespace rfgrasp::gbsp

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_PLANNER, rfgrasp::gbsp::GbspBaselinePlanner,
                      rfgrasp::plugin::Planner, "planner_gbsp", "1.0.0")
