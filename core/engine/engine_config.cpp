#include "core/engine/engine_config.hpp"

namespace rfgrasp::engine {

EngineConfig engineConfig(const config::CellConfig& cfg) {
  EngineConfig e;
  e.home_q = cfg.robot.home_q_rad;
  e.contact_recoveries = cfg.robot.contact_recoveries;
  e.workspace_W = cfg.workspace.bounds_W;
  e.table_height_m = cfg.workspace.table_height_m;
  e.map.workspace_W = cfg.workspace.bounds_W;
  e.map.table_height_m = cfg.workspace.table_height_m;
  e.localize.cycle_s = cfg.rf.read_cycle_s;
  e.localize.min_reads = cfg.rf.min_reads;
  e.localize.window_s = cfg.rf.window_s;
  e.localize.confident_sigma_m = cfg.rf.confident_sigma_m;
  e.localize.max_windows = cfg.rf.max_windows;
  for (const auto& bin : cfg.workspace.bins) e.bins[bin.name] = bin.drop_p_W;
  e.default_bin = cfg.workspace.default_bin;
  e.set_aside_p_W = setAsidePlace(cfg);
  const config::EngineSettings& en = cfg.engine;
  e.velocity_fraction = en.velocity_fraction.value_or(e.velocity_fraction);
  e.approach_height_m = en.approach_height_m.value_or(e.approach_height_m);
  e.lift_height_m = en.lift_height_m.value_or(e.lift_height_m);
  e.carry_height_m = en.carry_height_m.value_or(e.carry_height_m);
  e.grasp_view_height_m = en.grasp_view_height_m.value_or(e.grasp_view_height_m);
  e.grasp_site_view_m = en.grasp_site_view_m.value_or(e.grasp_site_view_m);
  e.max_servo_steps = en.max_servo_steps.value_or(e.max_servo_steps);
  e.servo_waypoints_per_plan = en.servo_waypoints_per_plan.value_or(e.servo_waypoints_per_plan);
  e.grip_force_n = en.grip_force_n.value_or(e.grip_force_n);
  e.grip_speed_m_s = en.grip_speed_m_s.value_or(e.grip_speed_m_s);
  e.set_aside_nearest = cfg.workspace.set_aside_nearest;
  return e;
}

geometry::Vec3 setAsidePlace(const config::CellConfig& cfg) {
  if (cfg.workspace.set_aside_p_W) return *cfg.workspace.set_aside_p_W;
  return geometry::Vec3(cfg.workspace.bounds_W.min.x() + 0.1, cfg.workspace.bounds_W.max.y() - 0.1,
                        cfg.workspace.table_height_m);
}

}  // namespace rfgrasp::engine
