// The task kinds and one target's search (paper Fig. 3): localize, explore, decide, grasp,
// verify, place, and again until the task's limits. The phases live in the files run.hpp lists.
#include "core/engine/mechanical_search.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/engine/crossing.hpp"
#include "core/engine/run.hpp"
#include "core/rf/epc.hpp"
#include "core/rf/inventory.hpp"
#include "core/vision/projection.hpp"

namespace rfgrasp::engine {

namespace {
// The elevation memory's cells (mapping::ElevationMemory).
constexpr double kMemoryResolution_m = 0.01;

mapping::ElevationMemory memoryFor(const EngineConfig& config) {
  const auto& ws = config.workspace_W;
  vision::HeightmapSpec grid;
  grid.origin_W = Vec3(ws.min.x(), ws.min.y(), config.table_height_m);
  grid.resolution_m = kMemoryResolution_m;
  grid.width_px =
      std::max(1, static_cast<int>(std::ceil((ws.max.x() - ws.min.x()) / kMemoryResolution_m)));
  grid.height_px =
      std::max(1, static_cast<int>(std::ceil((ws.max.y() - ws.min.y()) / kMemoryResolution_m)));
  // The config's validation keeps the workspace finite and non-empty, so the grid is valid.
  return *mapping::ElevationMemory::create(grid);
}
}  // namespace

Expected<rf::AntennaCalibration> measureRfCalibration(hw::RfReader& reader,
                                                      std::span<const rf::ReferenceTag> references,
                                                      const rf::LocalizerConfig& model,
                                                      double read_s) {
  auto reads = reader.readCycle(read_s);
  if (!reads) return std::unexpected(reads.error().withContext("RF calibration"));
  const auto antennas = reader.antennas();
  auto cal = rf::calibrateAntennas(*reads, references, antennas, model);
  if (!cal) return std::unexpected(cal.error().withContext("RF calibration"));
  return cal;
}

Expected<void> calibrateRf(hw::RfReader& reader, std::span<const rf::ReferenceTag> references,
                           rf::Localizer& localizer, double read_s) {
  auto cal = measureRfCalibration(reader, references, localizer.config(), read_s);
  if (!cal) return std::unexpected(cal.error());
  return localizer.setCalibration(*cal);
}

MechanicalSearch::MechanicalSearch(Devices devices, std::shared_ptr<const robot::RobotModel> robot,
                                   rf::Localizer localizer, rf::ClassCatalog catalog,
                                   EngineConfig config, PlannerProvider planner,
                                   GraspPolicyProvider grasp_policy, Clock clock)
    : dev_(devices),
      robot_(std::move(robot)),
      localizer_(std::move(localizer)),
      catalog_(std::move(catalog)),
      config_(std::move(config)),
      planner_(std::move(planner)),
      grasp_policy_(std::move(grasp_policy)),
      clock_(clock ? std::move(clock) : steadyClock()) {}

Run::Run(MechanicalSearch& engine, const TaskSpec& s, TaskObserver& o, const std::atomic<bool>& c)
    : e(engine),
      spec(s),
      obs(o),
      cancel(c),
      t0_s(engine.clock_()),
      contacts_left(engine.config_.contact_recoveries),
      seen(memoryFor(engine.config_)) {}

void Run::enter(Phase p) {
  if (p == phase) return;
  const double now = elapsed();
  if (!report.phases.empty()) report.phases.back().end_s = now;
  report.phases.push_back({p, now, now});
  phase = p;
  obs.onPhase(p);
}

// Localizes the target, takes the planner for this target and starts from where the camera
// looks at the workspace, with an empty map.
std::optional<Halt> Run::startSearch(Search& s) {
  if (rfGuided()) {
    enter(Phase::kLocalizing);
    auto fix = localize(s.target);
    if (!fix) {
      if (fix.error().code == ErrorCode::kUnavailable) {
        return faultHalt("RF reader without reads", fix.error());
      }
      return failure(fmt::format("tag {} is not seen by the reader ({}); is it in the cell?",
                                 rf::toHex(s.target), fix.error().message));
    }
    located(s.target, *fix);
    s.est = fix->estimate;
  }
  // Each slot is taken once per target (a hot swap applies from the next one on).
  s.planner = e.planner_ ? e.planner_() : nullptr;
  if (!s.planner) return failure("the planner slot is empty: no planner plugin is loaded");
  // Exploration starts from where the arm stands where its camera looks at the workspace
  // (the paper's trials start from such a pose; its first frame is the initial observation);
  // from home otherwise.
  if (auto q = currentQ();
      !q || !looksAtWorkspace(*e.robot_, *q, e.config_.home_q, e.config_.workspace_W,
                              e.config_.table_height_m)) {
    if (auto h = goHome(); h && !h->contact) return h;
  }
  auto map = mapping::WorldMap::create(e.config_.map);
  if (!map) return failure("world map: " + map.error().message);
  s.map = std::move(*map);
  return std::nullopt;
}

Run::Attempt Run::retrieveOne(const hw::Epc& target, const std::vector<hw::Epc>& also,
                              const PlaceFn& place, const PlaceGoal& goal,
                              std::set<std::string>& placed_epcs) {
  Search s{target, also, place, goal, placed_epcs};
  Attempt& out = s.out;
  const auto halted = [&](Halt h) {
    out.halt = std::move(h);
    return out;
  };
  if (auto h = startSearch(s)) return halted(*h);
  while (out.attempts < spec.max_grasp_attempts) {
    if (auto h = explore(s)) return halted(*h);

    // Grasping: heightmaps from the latest frames, the policy picks one grasp.
    enter(Phase::kGrasping);
    auto policy = e.grasp_policy_ ? e.grasp_policy_() : nullptr;
    if (!policy)
      return halted(failure("the grasp_policy slot is empty: no grasp policy is loaded"));
    Decision d = decideGrasp(s, *policy);
    if (d.halt) return halted(*d.halt);
    if (d.refusal) {
      // No safe grasp from this view: it counts as an attempt (nothing is executed), and the
      // task goes back to localizing and exploring, which moves the camera and the RF
      // estimate, instead of failing here.
      ++out.attempts;
      ++s.view_turn;
      s.last_refusal = *d.refusal;
      event(events::GraspRefused{out.attempts, s.last_refusal, d.decide_s});
      if (out.attempts >= spec.max_grasp_attempts) break;
      searchAgain(s);
      continue;
    }
    const plugin::GraspDecision& grasp = d.grasp;
    const geometry::Lean lean{grasp.tilt_rad, grasp.pitch_rad};
    ++out.attempts;
    ++report.grasp_attempts;
    Vec3 p = grasp.p_W;
    p.z() = std::max(p.z(), e.config_.table_height_m + 0.008);
    event(events::GraspAttempt{out.attempts, p, grasp.yaw_rad, lean.tilt_rad, lean.pitch_rad,
                               grasp.q_value, d.decide_s});
    const double reach = vision::connectedReach(d.maps, p, kHeldSurfaceDrop_m, kHeldRadiusMax_m);
    auto result = graspAt(p, grasp.yaw_rad, lean, reach);
    if (result.halt) return halted(*result.halt);
    if (result.note.empty()) {
      AfterLift after = rfGuided() ? dealWithLift(s, result, grasp, p, lean)
                                   : dealWithLiftByColor(s, grasp, p, lean);
      if (after.halt) return halted(*after.halt);
      if (after.done) return out;
      if (after.again) continue;
    } else {
      s.gotNothing({grasp.p_W, grasp.yaw_rad, result.immovable});
      event(events::GraspFailed{out.attempts, result.note});
    }
    if (auto h = backToView(s.last_view); h && !h->contact) return halted(*h);
    // The scene changed: map afresh and re-localize (the target may have moved).
    searchAgain(s);
  }
  out.reason = fmt::format("grasp limit reached: {} attempts without a verified grasp of {}",
                           out.attempts, rf::toHex(target));
  if (!s.last_refusal.empty()) out.reason += "; the grasp policy last said: " + s.last_refusal;
  return out;
}

void Run::searchAgain(Search& s) {
  s.map->reset();
  if (!rfGuided()) return;
  enter(Phase::kLocalizing);
  relocalize(s.target, s.est);
}

std::optional<Halt> Run::retrieve() {
  auto epc = rf::parseEpcHex(spec.epc_hex);
  if (!epc) return failure("epc: " + epc.error().message);
  if (spec.place_p_W && !e.config_.workspace_W.contains(*spec.place_p_W + Vec3(0, 0, 1e-3))) {
    return failure("place_position is outside the cell's workspace");
  }
  if (!spec.place_p_W) {
    if (auto h = noBin(spec.bin)) return h;
  }
  std::set<std::string> placed;
  auto place = [&](const hw::Epc&) {
    return spec.place_p_W ? placeAt(*spec.place_p_W) : placeInBin(spec.bin);
  };
  const PlaceGoal goal =
      spec.place_p_W ? positionGoal(*spec.place_p_W, kPlacePositionReach_m) : binGoalOf(spec.bin);
  Attempt a = retrieveOne(*epc, {}, place, goal, placed);
  report.items.push_back({spec.epc_hex, a.placed, a.attempts, a.placed ? "" : a.reason});
  if (a.halt) return a.halt;
  if (!a.placed) return failure(a.reason);
  // Placed: a contact on the way home after it (backed out of) does not undo that.
  if (auto h = goHome(); h && !h->contact) return h;
  return std::nullopt;
}

std::optional<Halt> Run::sort() {
  if (auto h = noBin(spec.bin)) return h;
  enter(Phase::kLocalizing);
  auto reads = read(e.config_.localize.window_s / 2);
  if (!reads) return faultHalt("RF reader without reads", reads.error());
  const rf::Inventory inv = rf::takeInventory(*reads, e.localizer_, &e.catalog_);
  std::vector<hw::Epc> targets;
  for (const auto& item : inv.items) {
    if (item.class_name && *item.class_name == spec.class_name) targets.push_back(item.epc);
  }
  if (targets.empty()) {
    return failure(fmt::format("no tag of class '{}' is seen in the cell", spec.class_name));
  }
  event(events::SortTargets{static_cast<int>(targets.size())});
  std::set<std::string> placed;
  auto place = [&](const hw::Epc&) { return placeInBin(spec.bin); };
  const PlaceGoal goal = binGoalOf(spec.bin);
  std::vector<std::string> missing;
  for (const auto& t : targets) {
    const std::string hex = rf::toHex(t);
    if (placed.contains(hex)) {
      report.items.push_back({hex, true, 0, ""});
      continue;
    }
    Attempt a = retrieveOne(t, targets, place, goal, placed);
    report.items.push_back({hex, a.placed, a.attempts, a.placed ? "" : a.reason});
    if (a.halt) return a.halt;
    if (!a.placed) missing.push_back(hex);
    if (auto h = goHome(); h && !h->contact) return h;
  }
  // Items placed along the way while retrieving another are reported as placed.
  for (auto& item : report.items) {
    if (placed.contains(item.epc_hex)) {
      item.placed = true;
      item.failure_reason.clear();
    }
  }
  std::erase_if(missing, [&](const std::string& m) { return placed.contains(m); });
  if (!missing.empty()) {
    return failure(fmt::format("{} of {} items of class '{}' could not be placed", missing.size(),
                               targets.size(), spec.class_name));
  }
  return std::nullopt;
}

std::optional<Halt> Run::inventory() {
  enter(Phase::kLocalizing);
  auto reads = read(e.config_.localize.window_s / 2);
  if (!reads) return faultHalt("RF reader without reads", reads.error());
  const rf::Inventory inv = rf::takeInventory(*reads, e.localizer_, &e.catalog_);
  for (const auto& item : inv.items) {
    InventoryEntry en;
    en.epc_hex = rf::toHex(item.epc);
    en.class_name = item.class_name.value_or("");
    en.read_count = item.read_count;
    en.last_seen_s = item.last_seen_s;
    if (item.estimate) {
      en.p_W = item.estimate->p_W;
      en.Sigma_p = item.estimate->Sigma_p;
    } else {
      en.Sigma_p = geometry::Mat3::Identity();  // seen but not located: 1 m std-dev
    }
    report.inventory.push_back(en);
  }
  event(events::InventoryTaken{static_cast<int>(report.inventory.size())});
  return std::nullopt;
}

TaskReport MechanicalSearch::run(const TaskSpec& spec, TaskObserver& observer,
                                 const std::atomic<bool>& cancel) {
  Run r(*this, spec, observer, cancel);
  std::optional<Halt> halt;
  if (auto ok = validate(spec); !ok) {
    halt = failure(ok.error().message);
  } else if (config_.guidance == EngineConfig::Guidance::kColor &&
             (!config_.target_color || spec.kind != TaskKind::kRetrieve)) {
    halt = failure(config_.target_color
                       ? "the colour-guided engine (the paper's baseline) runs retrieve tasks only"
                       : "the colour-guided engine (the paper's baseline) needs the target's "
                         "colour (engine target_color)");
  } else if (dev_.arm.fault().active()) {
    halt =
        Halt{TaskState::kFailed,
             "the arm is in fault (" + dev_.arm.fault().message + "); reset the cell first", true};
  } else {
    r.enter(r.rfGuided() ? Phase::kLocalizing : Phase::kExploring);
    switch (spec.kind) {
      case TaskKind::kRetrieve:
        halt = r.retrieve();
        break;
      case TaskKind::kSort:
        halt = r.sort();
        break;
      case TaskKind::kInventory:
        halt = r.inventory();
        break;
    }
  }
  if (!r.report.phases.empty()) r.report.phases.back().end_s = r.elapsed();
  if (halt) {
    r.report.state = halt->state;
    r.report.failure_reason = halt->reason;
    if (halt->cell_fault) r.report.cell_fault = halt->reason;
    if (halt->state == TaskState::kCanceled && !halt->cell_fault) {
      // Leave the arm still and the gripper as it is; the operator decides what is next.
      dev_.arm.stop();
    }
  } else {
    r.report.state = TaskState::kSucceeded;
  }
  if (!r.target_grasped) r.report.traveled_until_grasp_m = r.report.traveled_m;
  return r.report;
}

}  // namespace rfgrasp::engine
