// Exploration (RF-visual servoing, paper §IV): a frame, the map, a snapshot for the planner,
// the first waypoints of its plan where the whole arm stays clear of what the map holds, and
// again, until the planner's stop test fires (Eq. 2), it is stuck, a motion meets something the
// map does not hold, or max_servo_steps; then the task grasps from where it is. Relocalizes
// every fourth step. A halt only for a fault, a cancel, a failed planner or the exploration
// limit.
#include <fmt/format.h>

#include "core/engine/arm_sweep.hpp"
#include "core/engine/run.hpp"
#include "core/mapping/world_snapshot.hpp"
#include "core/vision/color_match.hpp"

namespace rfgrasp::engine {

std::optional<Halt> Run::explore(Search& s) {
  enter(Phase::kExploring);
  const Leg servoing(*this, &TravelBreakdown::exploring_m);
  s.frames.clear();
  int stuck = 0;
  for (int step = 0; step < e.config_.max_servo_steps; ++step) {
    if (auto h = checkCancel()) return h;
    JointVector q;
    auto frame = capture(q);
    if (!frame) return frame.error();
    const geometry::Pose T_W_C = frame->T_W_C;
    if (auto ok = s.map->integrate(*frame, T_W_C); !ok) {
      return failure("map integration: " + ok.error().message);
    }
    s.frames.push_back(*frame);
    if (s.frames.size() > 4) s.frames.erase(s.frames.begin());
    if (rfGuided() && step > 0 && step % 4 == 0) relocalize(s.target, s.est);
    mapping::SnapshotInputs in;
    in.q = q;
    in.T_W_C = T_W_C;
    in.intrinsics = frame->intrinsics;
    in.tag = belief(s.est);
    auto snap = mapping::makeWorldSnapshot(*s.map, in);
    if (!snap) return failure("world snapshot: " + snap.error().message);
    plugin::PlanRequest req;
    req.snapshot = &*snap;
    req.episode_step = s.episode_step++;
    req.explored_m = report.exploration_m;
    req.cancel = &cancel;
    if (e.config_.target_color) {
      req.target_color_pixels =
          vision::countColorPixels(*frame, *e.config_.target_color, e.config_.target_color_match);
    }
    const plugin::PlanResult plan = s.planner->plan(req);
    events::PlannerStep reported{step,
                                 plugin::toString(plan.outcome),
                                 plugin::toString(plan.termination),
                                 plan.cost,
                                 plan.solve_time_s,
                                 snap->tag_visible_fraction,
                                 {},
                                 {}};
    for (const auto& r : snap->regions)
      reported.regions.push_back({r.mean_W, r.Sigma, r.contains_tag});
    for (const auto& w : plan.waypoints) {
      reported.camera_path_W.push_back(e.robot_->cameraPose(w).translation());
    }
    event(std::move(reported));
    if (plan.outcome == plugin::PlanOutcome::kTerminated) break;
    if (plan.outcome == plugin::PlanOutcome::kCanceled) {
      return Halt{TaskState::kCanceled, "canceled by request", false};
    }
    if (plan.outcome == plugin::PlanOutcome::kFailed) return failure("planner: " + plan.message);
    // The planner's path is followed only as far as the whole arm stays clear of what the map
    // holds (none of an empty plan).
    std::string hit;
    const std::size_t clear =
        clearPrefix(*e.robot_, q, plan.waypoints, *snap->clearance, snap->workspace_W, &hit);
    if (clear < plan.waypoints.size()) {
      event(events::PlannerPathCut{step, static_cast<int>(plan.waypoints.size()),
                                   static_cast<int>(clear), hit});
    }
    if (clear == 0) {
      // No plan, or one that meets something at once: the planner cannot improve, and after
      // three such steps the engine grasps from here (declutter).
      if (++stuck >= 3) break;
      continue;
    }
    stuck = 0;
    // Receding horizon: the plan's first steps, then a new frame and a new plan.
    const std::size_t run =
        e.config_.servo_waypoints_per_plan > 0
            ? std::min(clear, static_cast<std::size_t>(e.config_.servo_waypoints_per_plan))
            : clear;
    hw::JointTrajectory traj;
    traj.points.push_back({q, 0.0});
    for (std::size_t i = 0; i < run; ++i) {
      traj.points.push_back({plan.waypoints[i], (i + 1) * e.config_.step_duration_s});
    }
    if (auto h = execute(traj)) {
      // Something the map does not hold stands on the way: grasp from here.
      if (h->contact) break;
      return h;
    }
    if (report.exploration_m > spec.max_exploration_m) {
      return failure(
          fmt::format("exploration limit reached: {:.2f} m travelled (limit {:.2f} m) "
                      "without a verified grasp",
                      report.exploration_m, spec.max_exploration_m));
    }
  }
  return std::nullopt;
}

}  // namespace rfgrasp::engine
