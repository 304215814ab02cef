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
  e.set_aside_nearest = cfg.workspace.set_aside_nearest;
  return e;
}

geometry::Vec3 setAsidePlace(const config::CellConfig& cfg) {
  if (cfg.workspace.set_aside_p_W) return *cfg.workspace.set_aside_p_W;
  return geometry::Vec3(cfg.workspace.bounds_W.min.x() + 0.1, cfg.workspace.bounds_W.max.y() - 0.1,
                        cfg.workspace.table_height_m);
}

}  // namespace rfgrasp::engine
