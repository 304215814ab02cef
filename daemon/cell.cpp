#include "daemon/cell.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <vector>

#include "sim/scene/generator.hpp"
#include "sim/scene/scenario_yaml.hpp"

namespace rfgrasp::daemon {

namespace {

// CellControl over the hardware interfaces.
class HardwareControl final : public CellControl {
 public:
  HardwareControl(hw::Arm& arm, hw::Gripper& gripper, Devices* devices, double camera_stale_s)
      : arm_(arm), gripper_(gripper), devices_(devices), camera_stale_s_(camera_stale_s) {}
  api::CellStatus status() override {
    api::CellStatus s;
    if (auto js = arm_.jointState()) s.q_rad.assign(js->q.data(), js->q.data() + kArmDof);
    if (auto g = gripper_.state()) {
      s.gripper_width_m = g->width_m;
      s.gripper_object_detected = g->object_detected;
    }
    return s;
  }
  void emergencyStop() override { arm_.stop(); }
  Expected<void> reset() override { return arm_.resetFault(); }
  Expected<void> ready() override {
    return devices_ != nullptr ? devicesReady(*devices_, camera_stale_s_) : armReady(arm_);
  }

 private:
  hw::Arm& arm_;
  hw::Gripper& gripper_;
  Devices* devices_;  // the real cell's drivers; null on the simulated cell
  double camera_stale_s_;
};

}  // namespace

Expected<sim::Scene> simScene(const config::CellConfig& cfg, const robot::RobotModel& robot) {
  if (!cfg.scenario_path.empty()) {
    auto scene = sim::loadScenarioFile(cfg.scenario_path);
    if (!scene) return std::unexpected(scene.error());
    return scene;
  }
  sim::GeneratorOptions g;
  g.kind = sim::ScenarioKind::kOcclusion;
  g.num_occluders = cfg.sim_occluders;
  g.seed = cfg.sim_seed;
  g.initial_q = cfg.robot.home_q_rad;
  g.initial_q_jitter_rad = 0.0;
  g.intrinsics = cfg.camera.intrinsics;
  g.camera_pose = [&robot](const JointVector& q) { return robot.cameraPose(q); };
  sim::keepCellLayout(cellLayout(cfg), robot, g);
  return sim::generateScenario(g);
}

engine::EngineConfig engineConfig(const config::CellConfig& cfg, const sim::Scene* scene) {
  return engine::engineConfig(scene != nullptr ? sim::withSceneBins(cfg, *scene) : cfg);
}

sim::CellLayout cellLayout(const config::CellConfig& cfg) {
  // Above the approach: the lift after the grasp goes higher still.
  return sim::CellLayout{cfg.robot.home_q_rad, engine::setAsidePlace(cfg),
                         engine::engineConfig(cfg).approach_height_m + 0.05};
}

hw::Arm& Cell::arm() { return devices.arm ? *devices.arm : sim->arm(); }
hw::Gripper& Cell::gripper() { return devices.gripper ? *devices.gripper : sim->gripper(); }
hw::Camera& Cell::camera() { return devices.camera ? *devices.camera : sim->camera(); }
hw::RfReader& Cell::reader() { return devices.reader ? *devices.reader : sim->rfReader(); }

Expected<std::unique_ptr<Cell>> openDevices(const config::CellConfig& cfg,
                                            std::shared_ptr<const robot::RobotModel> robot,
                                            const CellOverrides& overrides) {
  const bool real = cfg.hardware == config::HardwareKind::kReal;
  auto cell = std::make_unique<Cell>();
  cell->config = cfg;
  cell->robot = robot;
  // A simulated cell, or the one a real cell's emulators stand on.
  if (!real || cfg.devices.emulator) {
    auto scene = overrides.scene ? Expected<sim::Scene>(*overrides.scene) : simScene(cfg, *robot);
    if (!scene) return std::unexpected(scene.error());
    sim::SimCellOptions so = sim::simCellOptions(cfg);
    // Behind an emulator a reader's fault is the emulated reader's, on its protocol.
    if (real) so.faults.reader_after_cycles = -1;
    so.decals = overrides.decals;
    auto sim = sim::SimCell::create(*scene, *robot, so);
    if (!sim) return std::unexpected(sim.error());
    cell->sim = std::move(*sim);
    spdlog::info("simulated cell: scene '{}' with {} objects, {} occluders, {} covers, {} bins",
                 scene->name, scene->objects.size(), scene->occluders.size(), scene->covers.size(),
                 scene->place_bins.size());
    if (const auto& errors = cell->sim->calibrationErrors()) {
      spdlog::info("simulated installation off its config (sim.sensors): {}",
                   sim::describe(*errors));
    }
  }
  if (real) {
    auto devices = connectDevices(cfg, *robot, cell->sim.get());
    if (!devices) return std::unexpected(devices.error());
    cell->devices = std::move(*devices);
  }
  return cell;
}

Expected<std::unique_ptr<Cell>> buildCell(const config::CellConfig& cfg,
                                          std::shared_ptr<const robot::RobotModel> robot,
                                          PluginHost& plugins, const CellOverrides& overrides) {
  const bool real = cfg.hardware == config::HardwareKind::kReal;
  auto opened = openDevices(cfg, robot, overrides);
  if (!opened) return std::unexpected(opened.error());
  std::unique_ptr<Cell> cell = std::move(*opened);
  hw::Arm& arm = cell->arm();
  hw::Gripper& gripper = cell->gripper();
  hw::Camera& camera = cell->camera();
  hw::RfReader& reader = cell->reader();

  auto localizer = engine::localizerFor(cfg, reader);
  if (!localizer) return std::unexpected(localizer.error());
  if (cfg.rf.calibration) {
    spdlog::info("RF antennas calibrated from {} ({} reference tags, measured {})",
                 cfg.calibration_path, cfg.rf.calibration->reference_tags,
                 cfg.rf.calibration->measured);
  } else if (!cfg.rf.reference_tags.empty()) {
    spdlog::info("RF antennas calibrated from {} reference tags", cfg.rf.reference_tags.size());
  }
  // Installation: the reference tags were read and the antennas calibrated; the posts go.
  if (cell->sim && !cfg.rf.reference_tags.empty()) cell->sim->removeReferenceTags();
  if (cell->sim) cell->sim->startFaultPlan();  // sim.faults count from here: about to serve
  if (cell->devices.reader_emulator) {
    cell->devices.reader_emulator->planFault(cfg.sim_faults.reader_after_cycles,
                                             cfg.sim_faults.reader_silent);
  }
  rf::ClassCatalog catalog;
  if (!cfg.rf.catalog_path.empty()) {
    auto c = rf::loadClassCatalog(cfg.rf.catalog_path);
    if (!c) return std::unexpected(c.error());
    catalog = std::move(*c);
  }
  // A camera silent for longer than a capture waits is not ready.
  cell->control =
      std::make_unique<HardwareControl>(arm, gripper, real ? &cell->devices : nullptr,
                                        std::max(1.0, 2.0 * cfg.camera.frame_timeout_s));
  // The engine's captures go through the latest-frame keeper: the API serves the newest one.
  cell->frames = std::make_unique<LatestFrameCamera>(camera);
  engine::Devices dev{arm, gripper, *cell->frames, reader};
  engine::EngineConfig ec = engineConfig(cfg, cell->sim ? &cell->sim->scene() : nullptr);
  if (overrides.target_color) ec.target_color = overrides.target_color;
  if (overrides.color_guided) ec.guidance = engine::EngineConfig::Guidance::kColor;
  cell->engine_config = ec;
  for (const auto& rule : catalog.rules()) {
    if (std::ranges::find(cell->classes, rule.class_name) == cell->classes.end()) {
      cell->classes.push_back(rule.class_name);
    }
  }
  cell->engine = std::make_unique<engine::MechanicalSearch>(
      dev, robot, std::move(*localizer), std::move(catalog), std::move(ec),
      [&plugins] { return plugins.planner(); }, [&plugins] { return plugins.graspPolicy(); });
  return cell;
}

}  // namespace rfgrasp::daemon
