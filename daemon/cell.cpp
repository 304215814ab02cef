#include "daemon/cell.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "core/geometry/top_down.hpp"
#include "core/rf/epc.hpp"
#include "sim/scene/generator.hpp"
#include "sim/scene/scenario_yaml.hpp"
#include "sim/world/fixed_clearance.hpp"

namespace rfgrasp::daemon {

namespace {

// CellControl over the hardware interfaces.
class HardwareControl final : public CellControl {
 public:
  HardwareControl(hw::Arm& arm, hw::Gripper& gripper) : arm_(arm), gripper_(gripper) {}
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

 private:
  hw::Arm& arm_;
  hw::Gripper& gripper_;
};

}  // namespace

Expected<std::shared_ptr<const robot::RobotModel>> loadRobot(const config::CellConfig& cfg) {
  robot::ChainSpec spec{cfg.robot.base_link, cfg.robot.flange_link, cfg.robot.tcp_link,
                        cfg.robot.camera_link};
  auto model = robot::RobotModel::loadFile(cfg.robot.urdf_path, spec);
  if (!model) return std::unexpected(model.error());
  model->setBasePose(cfg.robot.T_W_B);
  model->setAccelerationLimits(cfg.robot.acceleration_limits_rad_s2);
  if (cfg.camera.T_F_C) model->setHandEye(*cfg.camera.T_F_C);
  if (auto ok = model->checkLimits(cfg.robot.home_q_rad); !ok) {
    return std::unexpected(ok.error().withContext(cfg.source_path + ": robot.home_q_rad"));
  }
  return std::make_shared<const robot::RobotModel>(std::move(*model));
}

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
  keepCellLayout(cfg, robot, g);
  return sim::generateScenario(g);
}

engine::EngineConfig engineConfig(const config::CellConfig& cfg, const sim::Scene* scene) {
  engine::EngineConfig e = engine::engineConfig(cfg);
  if (scene != nullptr) {
    for (const auto& bin : scene->place_bins) {
      // Drop point: above the bin's centre, clear of its rim.
      e.bins[bin.name] = bin.T_W_O * geometry::Vec3(0, 0, bin.size_m.z() + 0.12);
      if (e.default_bin.empty()) e.default_bin = bin.name;
    }
  }
  return e;
}

void keepCellLayout(const config::CellConfig& cfg, const robot::RobotModel& robot,
                    sim::GeneratorOptions& options) {
  const geometry::Vec3 p = engine::setAsidePlace(cfg);
  options.keep_clear.push_back({p.x(), p.y(), kSetAsideClearRadius_m});
  const double approach_m = layoutColumn_m();
  options.reachable = [&robot, home = cfg.robot.home_q_rad, approach_m](const geometry::Vec3& p_W,
                                                                        const sim::Scene& scene) {
    return reachableFromAbove(robot, home, p_W, approach_m) &&
           graspableAmongFixed(robot, home, p_W, approach_m, scene);
  };
}

namespace {

// Over the grasps of an item whose top is at top_W that the policies make (the tcp 2 cm into
// the item, never under 1.8 cm above the table; straight down or leaning 0.3 and 0.5 rad each
// way about either axis; 16 yaws over a full turn), at each of `offsets` from the top's centre:
// the largest of each one's least distance between the arm and the fixed bodies down its column
// (each distance capped at beyond_m); -infinity where the arm reaches none of them. A grasp is
// given up at the first pose no further than max(floor_m, the best so far), and the scan ends
// at the first grasp that keeps stop_m.
double bestColumnClearance(const robot::RobotModel& robot, const JointVector& seed_q,
                           const geometry::Vec3& top_W, double approach_m,
                           std::span<const geometry::Vec3> offsets,
                           const sim::FixedClearance& fixed, double beyond_m, double floor_m,
                           double stop_m) {
  constexpr double kDepth_m = 0.02, kMinTcpZ_m = 0.018;
  // Down the column from approach_m, as fractions of it.
  constexpr std::array<double, 4> kColumn = {1.0, 0.6, 0.3, 0.0};
  std::vector<geometry::Lean> leans = {{0.0, 0.0}};
  for (double a : {0.3, 0.5}) {
    for (double s : {1.0, -1.0}) {
      leans.push_back({s * a, 0.0});
      leans.push_back({0.0, s * a});
    }
  }
  const geometry::Vec3 centre(top_W.x(), top_W.y(), std::max(top_W.z() - kDepth_m, kMinTcpZ_m));
  double best = -std::numeric_limits<double>::infinity();
  for (const geometry::Lean& lean : leans) {
    for (const geometry::Vec3& off : offsets) {
      for (int k = 0; k < 16; ++k) {
        const geometry::Pose at = geometry::graspPose(centre + off, k * geometry::kPi / 8, lean);
        JointVector q = seed_q;
        double least = beyond_m;
        bool whole = true;
        for (double f : kColumn) {
          auto next =
              robot.inverseKinematicsNearest(geometry::backAlongTool(at, f * approach_m), q);
          if (next) least = std::min(least, fixed.distance(*next, beyond_m));
          if (!next || least <= std::max(floor_m, best)) {
            whole = false;
            break;
          }
          q = *next;
        }
        if (!whole) continue;
        best = least;
        if (best >= stop_m) return best;
      }
    }
  }
  return best;
}

}  // namespace

bool graspableAmongFixed(const robot::RobotModel& robot, const JointVector& seed_q,
                         const geometry::Vec3& top_W, double approach_m, const sim::Scene& scene) {
  const sim::FixedClearance fixed(scene, robot);
  // At the centre or 1 cm to a side; any distance above 0 will do: the first such grasp ends
  // the scan.
  constexpr double d = 0.01;
  const std::array<geometry::Vec3, 5> offsets = {geometry::Vec3::Zero(), geometry::Vec3(d, 0, 0),
                                                 geometry::Vec3(-d, 0, 0), geometry::Vec3(0, d, 0),
                                                 geometry::Vec3(0, -d, 0)};
  return bestColumnClearance(robot, seed_q, top_W, approach_m, offsets, fixed, 0.01, 0.0,
                             std::numeric_limits<double>::min()) > 0.0;
}

double layoutColumn_m() {
  // Above the approach: the lift after the grasp goes higher still.
  return engine::EngineConfig{}.approach_height_m + 0.05;
}

std::optional<double> fixedGraspClearance(const robot::RobotModel& robot, const JointVector& seed_q,
                                          const geometry::Vec3& top_W, double approach_m,
                                          const sim::Scene& scene, double beyond_m) {
  const sim::FixedClearance fixed(scene, robot);
  // Grasp points within 2 cm of the top's centre in x and y, 1 cm apart: the policies grasp
  // anywhere on a top, and the larger ones reach that far (on the smallest, 3 cm across, the
  // outer points lie off it, so the room can come out more than a grasp of it has).
  std::vector<geometry::Vec3> offsets;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) offsets.emplace_back(0.01 * i, 0.01 * j, 0.0);
  }
  const double best =
      bestColumnClearance(robot, seed_q, top_W, approach_m, offsets, fixed, beyond_m,
                          -std::numeric_limits<double>::infinity(), beyond_m);
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

std::optional<double> objectFixedClearance(const config::CellConfig& cfg,
                                           const robot::RobotModel& robot, const sim::Scene& scene,
                                           const sim::Object& object) {
  const geometry::Vec3 top =
      object.T_W_O * geometry::Vec3(0, 0, sim::localHalfExtents(object.shape).z());
  return fixedGraspClearance(robot, cfg.robot.home_q_rad, top, layoutColumn_m(), scene);
}

bool reachableFromAbove(const robot::RobotModel& robot, const JointVector& seed_q,
                        const geometry::Vec3& p_W, double approach_m) {
  for (int k = 0; k < 8; ++k) {
    geometry::Pose T = geometry::topDownPose(p_W, k * geometry::kPi / 8);
    if (!robot.inverseKinematicsNearest(T, seed_q)) continue;
    T.translation().z() += approach_m;
    if (robot.inverseKinematicsNearest(T, seed_q)) return true;
  }
  return false;
}

Expected<std::unique_ptr<Cell>> buildCell(const config::CellConfig& cfg,
                                          std::shared_ptr<const robot::RobotModel> robot,
                                          PluginHost& plugins, const CellOverrides& overrides) {
  if (cfg.hardware == config::HardwareKind::kReal) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("{}: cell.hardware is 'real', but this build has no drivers for the "
                            "UR5e, 2F-85, D415 or the RFID reader; use 'sim'",
                            cfg.source_path));
  }
  auto cell = std::make_unique<Cell>();
  cell->config = cfg;
  cell->robot = robot;
  auto scene = overrides.scene ? Expected<sim::Scene>(*overrides.scene) : simScene(cfg, *robot);
  if (!scene) return std::unexpected(scene.error());
  sim::SimCellOptions opts = sim::simCellOptions(cfg);
  auto sim = sim::SimCell::create(*scene, *robot, opts);
  if (!sim) return std::unexpected(sim.error());
  cell->sim = std::move(*sim);
  spdlog::info("simulated cell: scene '{}' with {} objects, {} occluders, {} covers, {} bins",
               scene->name, scene->objects.size(), scene->occluders.size(), scene->covers.size(),
               scene->place_bins.size());

  rf::LocalizerConfig lc;
  lc.offset_model = cfg.rf.reference_tags.empty() ? rf::OffsetModel::kPerTagAntenna
                                                  : rf::OffsetModel::kCalibratedAntennas;
  auto localizer = rf::Localizer::create(cell->sim->rfReader().antennas(), lc);
  if (!localizer) return std::unexpected(localizer.error().withContext("RF localizer"));
  if (!cfg.rf.reference_tags.empty()) {
    // Installation: read the reference tags, calibrate, and take the posts away.
    std::vector<rf::ReferenceTag> refs;
    for (const auto& r : cfg.rf.reference_tags) {
      auto epc = rf::parseEpcHex(r.epc_hex);
      if (!epc)
        return std::unexpected(epc.error().withContext(cfg.source_path + ": rf.reference_tags"));
      refs.push_back({*epc, r.p_W});
    }
    if (auto ok = engine::calibrateRf(cell->sim->rfReader(), refs, *localizer); !ok) {
      return std::unexpected(ok.error());
    }
    cell->sim->removeReferenceTags();
    spdlog::info("RF antennas calibrated from {} reference tags", refs.size());
  }
  cell->sim->startFaultPlan();  // sim.faults count from here: the cell is about to serve
  rf::ClassCatalog catalog;
  if (!cfg.rf.catalog_path.empty()) {
    auto c = rf::loadClassCatalog(cfg.rf.catalog_path);
    if (!c) return std::unexpected(c.error());
    catalog = std::move(*c);
  }
  hw::Arm& arm = cell->sim->arm();
  hw::Gripper& gripper = cell->sim->gripper();
  cell->control = std::make_unique<HardwareControl>(arm, gripper);
  engine::Devices dev{arm, gripper, cell->sim->camera(), cell->sim->rfReader()};
  engine::EngineConfig ec = engineConfig(cfg, &cell->sim->scene());
  if (overrides.target_color) ec.target_color = overrides.target_color;
  cell->engine = std::make_unique<engine::MechanicalSearch>(
      dev, robot, std::move(*localizer), std::move(catalog), std::move(ec),
      [&plugins] { return plugins.planner(); }, [&plugins] { return plugins.graspPolicy(); });
  return cell;
}

}  // namespace rfgrasp::daemon
