#include "core/engine/mechanical_search.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <set>
#include <span>
#include <string_view>

#include "core/engine/arm_sweep.hpp"
#include "core/engine/crossing.hpp"
#include "core/engine/place_goal.hpp"
#include "core/geometry/top_down.hpp"
#include "core/hw/trajectory.hpp"
#include "core/mapping/snapshot.hpp"
#include "core/rf/epc.hpp"
#include "core/rf/inventory.hpp"
#include "core/vision/elevation_memory.hpp"
#include "core/vision/projection.hpp"

namespace rfgrasp::engine {

using geometry::graspPose;
using geometry::kPi;
using geometry::Pose;
using geometry::topDownPose;
using geometry::Vec3;
using geometry::yawOf;

namespace {

// Why a task stops before its end.
struct Halt {
  TaskState state = TaskState::kFailed;
  std::string reason;
  bool cell_fault = false;
  /// A protective stop the arm backed out of (Run::backOut): the motion did not get there, and
  /// the task may go on.
  bool contact = false;
};

Halt faultHalt(const std::string& what, const Error& e) {
  return Halt{TaskState::kFailed, fmt::format("{}: {}", what, e.message), true};
}

// How a contact's reason starts (Run::backOut).
constexpr const char* kBackedOut = "the arm met something and backed out: ";

// A cell fault's or a contact's reason with the motion it happened in ("arm fault during the
// lift: ...").
Halt during(const std::string& motion, Halt h) {
  if (h.cell_fault && h.reason.rfind("arm fault: ", 0) == 0) {
    h.reason = fmt::format("arm fault during {}: {}", motion, h.reason.substr(11));
  }
  if (h.contact && h.reason.rfind(kBackedOut, 0) == 0) {
    h.reason = fmt::format("the arm met something during {} and backed out: {}", motion,
                           h.reason.substr(std::string_view(kBackedOut).size()));
  }
  return h;
}

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out.push_back(c);
  }
  return out;
}

// Carrying: what the gripper holds crosses the highest thing seen by this much, plus, where the
// arm reaches that high, kHangTilt of its hang: held off its centre of mass (an open box by one
// wall) it tilts, and its lowest corner hangs lower than the grasp was above the table.
constexpr double kCarryClearance_m = 0.04;
constexpr double kHangTilt = 0.15;
// Putting down: what the gripper holds is let go this far above what is under it.
constexpr double kDropClearance_m = 0.03;
// What the gripper holds spans at least this far from the fingers sideways, and at most the
// larger (an open box lifted by one wall: up to its diagonal); see heldRadius. It is measured
// on the surface the grasp closes on, down to kHeldSurfaceDrop_m below its top, plus a margin.
constexpr double kHeldRadiusMin_m = 0.08;
constexpr double kHeldRadiusMax_m = 0.45;
constexpr double kHeldSurfaceDrop_m = 0.04;
constexpr double kHeldRadiusMargin_m = 0.02;
// A tag that rose with what is held may lie this far below the table under the grasp, for the
// held fit's spread (heldVolume_E).
constexpr double kHeldVolumeBelow_m = 0.03;
// The elevation memory's cells (vision::ElevationMemory).
constexpr double kMemoryResolution_m = 0.01;
// Frames taken with something held leave this much around what is held out of the memory.
constexpr double kHeldViewMargin_m = 0.03;
// Fingers closed narrower than this hold no item (the thinnest the cell handles is 3 cm across)
// but a wall or a rim: the wall of a box the target may lie in, whose tag then rises with it.
constexpr double kThinnestItem_m = 0.015;
// A carry across a way partly never seen looks along it at most this often (lookAlongTheWay).
constexpr int kWayLooks = 4;
// A carry that met something with an item held plans again with the item hanging this much
// lower, at most this often (dropAt).
constexpr double kContactHang_m = 0.05;
constexpr int kContactReplans = 2;
// Straight tcp motions (movePath): the tool turns at most this much between two waypoints, and
// none of the arm's first five joints may turn more (that is a change of IK branch).
constexpr double kMaxTurnStep_rad = 0.25;
constexpr double kMaxArmJointStep_rad = 0.6;
// The shortest time between two waypoints of the engine's own motions.
constexpr double kMinStep_s = 0.04;
// Grasp views after a refusal: the camera this far off the target (see moveToGraspView).
constexpr double kViewShift_m = 0.08;
// A lean over a grasp turns the tool about the tcp; where that turn would sweep the gripper or
// the camera through what was seen, it is made up to this many steps this far further up the
// tool's line, each checked at this many points of the turn with the links' spheres grown by
// the margin.
constexpr int kLeanRaises = 4;
constexpr double kLeanRaise_m = 0.04;
constexpr int kLeanChecks = 6;
// A grasp view's arm stands this far clear of what was seen (moveToGraspView).
constexpr double kViewMargin_m = 0.02;
constexpr double kLeanMargin_m = 0.01;
// Setting aside: no nearer the target than this, so as not to bury it again.
constexpr double kSetAsideAway_m = 0.25;
// ... and where nothing seen rises above kFreeHeight_m within what is held plus this margin.
constexpr double kSetAsideMargin_m = 0.02;
constexpr double kFreeHeight_m = 0.02;
// The cell's bins stand within this of their drop points (EngineConfig::bins).
constexpr double kBinRadius_m = 0.2;
// A placed tag's fix may lie this many of its rms sigmas beyond the place's reach and still
// count as there.
constexpr double kPlaceSigmas = 3.0;
// A tag put down at a place position is found this far from it at most (the item's size).
constexpr double kPlacePositionReach_m = 0.1;
}  // namespace

namespace {

// Pixel i of `frame` has the colour `linear_rgb` within `tolerance`. Compared in normalised
// chromaticity plus brightness, so that lighting changes of intensity matter less than hue (the
// baseline still suffers from colour casts, as in the paper).
class ColorMatch {
 public:
  ColorMatch(const Vec3& linear_rgb, double tolerance)
      : valid_(linear_rgb.sum() > 0.0),
        chroma_(valid_ ? Vec3(linear_rgb / linear_rgb.sum()) : Vec3::Zero()),
        tolerance_(tolerance) {}
  bool operator()(const hw::RgbdFrame& frame, std::size_t i) const {
    if (!valid_) return false;
    const Vec3 c(toLinear(frame.rgb[3 * i]), toLinear(frame.rgb[3 * i + 1]),
                 toLinear(frame.rgb[3 * i + 2]));
    const double sum = c.sum();
    if (sum < 0.05) return false;  // too dark to tell
    return (c / sum - chroma_).norm() < tolerance_;
  }

 private:
  static double toLinear(std::uint8_t v) {
    const double c = v / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  }
  bool valid_;
  Vec3 chroma_;
  double tolerance_;
};

}  // namespace

int MechanicalSearch::countColorPixels(const hw::RgbdFrame& frame, const Vec3& linear_rgb,
                                       double tolerance) {
  const ColorMatch match(linear_rgb, tolerance);
  int count = 0;
  const std::size_t n = frame.rgb.size() / 3;
  for (std::size_t i = 0; i < n; ++i) count += match(frame, i) ? 1 : 0;
  return count;
}

std::optional<Vec3> MechanicalSearch::colorCentroid(const hw::RgbdFrame& frame,
                                                    const Vec3& linear_rgb, double tolerance) {
  const ColorMatch match(linear_rgb, tolerance);
  const auto& K = frame.intrinsics;
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width_px + u;
      if (i >= frame.depth_m.size() || 3 * i + 2 >= frame.rgb.size()) continue;
      const double d = frame.depth_m[i];
      if (d <= 0.0 || !match(frame, i)) continue;
      sum += frame.T_W_C * Vec3((u - K.cx_px) * d / K.fx_px, (v - K.cy_px) * d / K.fy_px, d);
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return Vec3(sum / count);
}

Expected<void> calibrateRf(hw::RfReader& reader, std::span<const rf::ReferenceTag> references,
                           rf::Localizer& localizer, double read_s) {
  auto reads = reader.readCycle(read_s);
  if (!reads) return std::unexpected(reads.error().withContext("RF calibration"));
  const auto antennas = reader.antennas();
  auto cal = rf::calibrateAntennas(*reads, references, antennas, localizer.config());
  if (!cal) return std::unexpected(cal.error().withContext("RF calibration"));
  return localizer.setCalibration(*cal);
}

MechanicalSearch::MechanicalSearch(Devices devices, std::shared_ptr<const robot::RobotModel> robot,
                                   rf::Localizer localizer, rf::ClassCatalog catalog,
                                   EngineConfig config, PlannerProvider planner,
                                   GraspPolicyProvider grasp_policy)
    : dev_(devices),
      robot_(std::move(robot)),
      localizer_(std::move(localizer)),
      catalog_(std::move(catalog)),
      config_(std::move(config)),
      planner_(std::move(planner)),
      grasp_policy_(std::move(grasp_policy)) {}

// The state of one task run.
struct MechanicalSearch::Run {
  MechanicalSearch& e;
  const TaskSpec& spec;
  TaskObserver& obs;
  const std::atomic<bool>& cancel;
  TaskReport report;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  Phase phase = Phase::kQueued;
  bool target_grasped = false;
  // The part of report.until_grasp the arm's motions count to now (Leg).
  double* counting = nullptr;
  // What the gripper holds may hang this far below the tcp (from the grasp down to the table,
  // the most it can); 0 with empty fingers.
  double held_hang_m = 0.0;
  // ... and may reach this far sideways from the fingers (what it spans: see heldRadius).
  double held_radius_m = 0.0;
  // Protective stops this task may still back out of (EngineConfig::contact_recoveries).
  int contacts_left = 0;
  // What the arm said of the latest contact it was let off (a grasp's descent or lift).
  std::string last_contact;
  // What every frame of this task saw of the table, for carrying and setting aside what the
  // gripper holds: the grasp decision's heightmaps show only the latest views.
  vision::ElevationMemory seen;

  Run(MechanicalSearch& engine, const TaskSpec& s, TaskObserver& o, const std::atomic<bool>& c)
      : e(engine),
        spec(s),
        obs(o),
        cancel(c),
        contacts_left(engine.config_.contact_recoveries),
        seen(memoryFor(engine.config_)) {}

  static vision::ElevationMemory memoryFor(const EngineConfig& config) {
    const auto& ws = config.workspace_W;
    vision::HeightmapSpec grid;
    grid.origin_W = Vec3(ws.min.x(), ws.min.y(), config.table_height_m);
    grid.resolution_m = kMemoryResolution_m;
    grid.width_px = std::max(1, static_cast<int>(std::ceil((ws.max.x() - ws.min.x()) / kMemoryResolution_m)));
    grid.height_px = std::max(1, static_cast<int>(std::ceil((ws.max.y() - ws.min.y()) / kMemoryResolution_m)));
    // The config's validation keeps the workspace finite and non-empty, so the grid is valid.
    return *vision::ElevationMemory::create(grid);
  }

  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  void enter(Phase p) {
    if (p == phase) return;
    const double now = elapsed();
    if (!report.phases.empty()) report.phases.back().end_s = now;
    report.phases.push_back({p, now, now});
    phase = p;
    obs.onPhase(p);
  }

  void event(const std::string& type, const std::string& json) { obs.onEvent(type, json); }

  // While one lives, the arm's motions count to `part` of report.until_grasp; nested, the
  // innermost counts, and the one before it again once it ends.
  struct Leg {
    Run& r;
    double* before;
    Leg(Run& run, double TravelBreakdown::*part) : r(run), before(run.counting) {
      r.counting = &(r.report.until_grasp.*part);
    }
    ~Leg() { r.counting = before; }
    Leg(const Leg&) = delete;
    Leg& operator=(const Leg&) = delete;
  };

  std::optional<Halt> checkCancel() const {
    if (cancel.load()) return Halt{TaskState::kCanceled, "canceled by request", false};
    return std::nullopt;
  }

  // --- motion -----------------------------------------------------------------------------
  Expected<JointVector> currentQ() {
    auto s = e.dev_.arm.jointState();
    if (!s) return std::unexpected(s.error());
    return s->q;
  }

  double pathLength(const hw::JointTrajectory& traj) const {
    double len = 0.0;
    Vec3 prev = e.robot_->tcpPose(traj.points.front().q).translation();
    for (std::size_t i = 1; i < traj.points.size(); ++i) {
      for (int k = 1; k <= 4; ++k) {
        const JointVector q = traj.points[i - 1].q + (traj.points[i].q - traj.points[i - 1].q) * (k / 4.0);
        const Vec3 p = e.robot_->tcpPose(q).translation();
        len += (p - prev).norm();
        prev = p;
      }
    }
    return len;
  }

  // Executes a trajectory; a fault ends the task (cell fault) unless `tolerate_contact`, in
  // which case a protective stop is reset and reported as `contact` (a blocked grasp approach).
  // Otherwise a protective stop, while the task may still back out of one, is backed out of
  // (backOut): a halt without a fault, marked `contact`.
  std::optional<Halt> execute(const hw::JointTrajectory& traj, bool tolerate_contact = false,
                              bool* contact = nullptr) {
    if (auto h = checkCancel()) return h;
    auto r = e.dev_.arm.execute(traj, &cancel);
    if (!r) return faultHalt("arm refused a motion", r.error());
    // Distance actually travelled: up to where the arm stopped.
    hw::JointTrajectory done = traj;
    std::size_t passed = traj.points.size();  // waypoints behind the arm where it stopped
    if (r->status != hw::ExecutionResult::Status::kCompleted) {
      // Truncate to the final state (approximation: the path to the nearest waypoint).
      std::size_t best = 0;
      double best_d = 1e9;
      for (std::size_t i = 0; i < traj.points.size(); ++i) {
        const double d = (traj.points[i].q - r->final_state.q).norm();
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
      done.points.resize(best + 1);
      done.points.push_back({r->final_state.q, done.points.back().time_from_start_s + 1.0});
      passed = std::max<std::size_t>(best, 1);  // the nearest may lie just ahead
    }
    if (done.points.size() >= 2) {
      const double len = pathLength(done);
      report.traveled_m += len;
      // Servoing (its Leg is current) counts to exploration_m over the whole task.
      if (counting == &report.until_grasp.exploring_m) report.exploration_m += len;
      if (!target_grasped) {
        report.traveled_until_grasp_m = report.traveled_m;
        if (counting != nullptr) *counting += len;
      }
    }
    switch (r->status) {
      case hw::ExecutionResult::Status::kCompleted: return std::nullopt;
      case hw::ExecutionResult::Status::kCanceled:
        return Halt{TaskState::kCanceled, "canceled by request; the arm stopped", false};
      case hw::ExecutionResult::Status::kFaulted:
        if (tolerate_contact && r->fault.kind == hw::FaultKind::kProtectiveStop) {
          if (auto reset = e.dev_.arm.resetFault(); !reset) {
            return faultHalt("arm fault could not be cleared", reset.error());
          }
          if (contact != nullptr) *contact = true;
          last_contact = r->fault.message;
          return std::nullopt;
        }
        if (r->fault.kind == hw::FaultKind::kProtectiveStop && contacts_left > 0) {
          std::vector<JointVector> back{r->final_state.q};
          for (std::size_t i = passed; i-- > 0;) back.push_back(traj.points[i].q);
          return backOut(back, r->fault.message);
        }
        {
          const Vec3 at = e.robot_->tcpPose(r->final_state.q).translation();
          return Halt{TaskState::kFailed,
                      fmt::format("arm fault: {} (the tcp stopped at [{:.3f} {:.3f} {:.3f}])",
                                  r->fault.message, at.x(), at.y(), at.z()),
                      true};
        }
    }
    return std::nullopt;
  }

  // After a protective stop the task may go on from: resets the fault and takes the arm back
  // along `way` (from where it stopped through the waypoints it had passed, to where the motion
  // began), tolerating the contact it was stopped in, which a force-limited arm may withdraw
  // from. Reported as a task.contact event. A halt without a fault, marked `contact`, for the
  // caller to take as a motion that did not get there (a fault on the way back: a cell fault).
  std::optional<Halt> backOut(const std::vector<JointVector>& way, const std::string& why) {
    --contacts_left;
    if (auto reset = e.dev_.arm.resetFault(); !reset) {
      return faultHalt("arm fault could not be cleared", reset.error());
    }
    const Vec3 at = e.robot_->tcpPose(way.front()).translation();
    event("contact", fmt::format("{{\"fault\": \"{}\", \"tcp_p_W\": [{:.4f}, {:.4f}, {:.4f}], "
                                 "\"recoveries_left\": {}}}",
                                 jsonEscape(why), at.x(), at.y(), at.z(), contacts_left));
    hw::JointTrajectory traj;
    double t = 0.0;
    for (const JointVector& q : way) {
      if (!traj.points.empty()) {
        t += hw::segmentDuration(traj.points.back().q, q, e.robot_->limits(),
                                 e.config_.velocity_fraction, kMinStep_s);
      }
      traj.points.push_back({q, t});
    }
    if (traj.points.size() >= 2) {
      if (auto h = execute(traj, true)) return h;
    }
    return Halt{TaskState::kFailed,
                fmt::format("{}{} (the tcp stopped at [{:.3f} {:.3f} {:.3f}])", kBackedOut, why,
                            at.x(), at.y(), at.z()),
                false, true};
  }

  std::optional<Halt> moveJoints(const JointVector& goal) {
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    if ((goal - *q).cwiseAbs().maxCoeff() < 1e-6) return std::nullopt;
    return execute(hw::timeParameterize(*q, goal, e.robot_->limits(), e.config_.velocity_fraction, 30));
  }

  // The arm keeps the way its elbow bends at home (the side every IK solution of the engine's
  // motions is taken from; crossing.hpp's CrossingSpec::elbow).
  robot::RobotModel::ElbowSide elbowSide() const {
    return e.config_.home_q[2] < 0.0 ? robot::RobotModel::ElbowSide::kNegative
                                     : robot::RobotModel::ElbowSide::kPositive;
  }
  Expected<JointVector> ik(const Pose& T, const JointVector& seed) const {
    return e.robot_->inverseKinematicsNearest(T, seed, elbowSide());
  }

  // A straight line of the tcp to `target` (IK at each waypoint, nearest to the previous).
  std::optional<Halt> moveLinear(const Pose& target, bool tolerate_contact = false,
                                 bool* contact = nullptr, int steps = 12) {
    return movePath(std::span(&target, 1), tolerate_contact, contact, steps);
  }

  // Straight lines of the tcp through `targets` in turn, `steps` waypoints each, in one motion.
  std::optional<Halt> movePath(std::span<const Pose> targets, bool tolerate_contact = false,
                               bool* contact = nullptr, int steps = 12) {
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    Pose start = e.robot_->tcpPose(*q);
    hw::JointTrajectory traj;
    traj.points.push_back({*q, 0.0});
    JointVector prev = *q;
    double t = 0.0;
    for (const Pose& target : targets) {
      // Turns of the tool are split finely enough to follow.
      const double turn = geometry::rotationDistance(start.linear(), target.linear());
      const int n = std::max(steps, static_cast<int>(std::ceil(turn / kMaxTurnStep_rad)));
      for (int k = 1; k <= n; ++k) {
        const Pose T = geometry::interpolatePose(start, target, static_cast<double>(k) / n);
        auto next = ik(T, prev);
        if (!next) {
          return Halt{TaskState::kFailed,
                      fmt::format("cannot reach [{:.3f} {:.3f} {:.3f}]: {}", T.translation().x(),
                                  T.translation().y(), T.translation().z(), next.error().message),
                      false};
        }
        // Between two waypoints the joints move in a straight line: a jump of the arm's joints
        // there is another IK branch, and the arm would sweep far off the tcp's line.
        const double jump = (*next - prev).head<5>().cwiseAbs().maxCoeff();
        if (jump > kMaxArmJointStep_rad) {
          return Halt{TaskState::kFailed,
                      fmt::format("cannot follow a straight line to [{:.3f} {:.3f} {:.3f}]: the "
                                  "arm would have to change its configuration on the way (a "
                                  "joint turns {:.2f} rad between two waypoints {:.3f} m apart)",
                                  target.translation().x(), target.translation().y(),
                                  target.translation().z(), jump,
                                  (T.translation() - e.robot_->tcpPose(prev).translation()).norm()),
                      false};
        }
        t += hw::segmentDuration(prev, *next, e.robot_->limits(), e.config_.velocity_fraction,
                                 kMinStep_s);
        traj.points.push_back({*next, t});
        prev = *next;
      }
      start = target;
    }
    return execute(traj, tolerate_contact, contact);
  }

  // Joint-space move to a pose (used for big moves: to pre-grasp, to the bin).
  std::optional<Halt> moveTo(const Pose& target) {
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    auto goal = ik(target, *q);
    if (!goal) {
      return Halt{TaskState::kFailed,
                  fmt::format("cannot reach [{:.3f} {:.3f} {:.3f}]: {}", target.translation().x(),
                              target.translation().y(), target.translation().z(),
                              goal.error().message),
                  false};
    }
    return moveJoints(*goal);
  }

  // --- perception ---------------------------------------------------------------------------
  // A frame with its camera pose from the joint state at capture (whatever the driver set).
  std::expected<hw::RgbdFrame, Halt> capture(JointVector& q_out) {
    auto frame = e.dev_.camera.capture();
    if (!frame) return std::unexpected(faultHalt("camera without frames", frame.error()));
    auto q = currentQ();
    if (!q) return std::unexpected(faultHalt("arm did not report its joint state", q.error()));
    q_out = *q;
    frame->T_W_C = e.robot_->cameraPose(*q);
    // What the gripper holds hangs in view below the fingers; the cells under it keep what was
    // seen of them before.
    std::optional<vision::ElevationMemory::Disc> held;
    if (held_hang_m > 0.0) {
      held = vision::ElevationMemory::Disc{e.robot_->tcpPose(*q).translation(),
                                           heldRadius() + kHeldViewMargin_m};
    }
    if (auto ok = seen.observe(*frame, held); !ok) {
      return std::unexpected(faultHalt("camera frame unusable", ok.error()));
    }
    return std::move(*frame);
  }

  Expected<std::vector<hw::TagRead>> read(double duration_s) {
    auto reads = e.dev_.reader.readCycle(duration_s);
    if (!reads) return std::unexpected(reads.error());
    return reads;
  }

  void located(const hw::Epc& epc, const rf::Fix& fix) {
    const rf::TagEstimate& est = fix.estimate;
    event("tag_located", fmt::format("{{\"epc\": \"{}\", \"p_W\": [{:.4f}, {:.4f}, {:.4f}], "
                                     "\"sigma_m\": {:.4f}, \"windows\": {}, \"reads\": {}}}",
                                     rf::toHex(epc), est.p_W.x(), est.p_W.y(), est.p_W.z(),
                                     rf::rmsSigma(est), fix.windows, est.read_count));
  }

  // Locates `epc` again into `est` (a tag_located event); where it has no reads now, `est`
  // stays as it was.
  void relocalize(const hw::Epc& epc, rf::TagEstimate& est) {
    if (auto again = localize(epc)) {
      est = again->estimate;
      located(epc, *again);
    }
  }

  // Gathers reads of `epc` into a fix as the read plan says.
  Expected<rf::Fix> localize(const hw::Epc& epc) {
    return rf::locateTag(
        e.localizer_, epc, [&](double duration_s) { return read(duration_s); }, e.config_.localize,
        &cancel);
  }

  belief::TagBelief belief(const rf::TagEstimate& t) const {
    return belief::TagBelief{true, t.p_W, t.Sigma_p};
  }

  // --- one target ---------------------------------------------------------------------------
  struct Attempt {
    bool placed = false;
    int attempts = 0;
    std::string reason;
    std::optional<Halt> halt;
  };

  // Explores and grasps until `target` (or, for sort, any of `also`) is in hand and placed.
  Attempt retrieveOne(const hw::Epc& target, const std::vector<hw::Epc>& also,
                      const std::function<std::optional<Halt>(const hw::Epc&)>& place,
                      const PlaceGoal& goal, std::set<std::string>& placed_epcs) {
    Attempt out;
    enter(Phase::kLocalizing);
    auto fix = localize(target);
    if (!fix) {
      if (fix.error().code == ErrorCode::kUnavailable) {
        out.halt = faultHalt("RF reader without reads", fix.error());
      } else {
        out.halt = Halt{TaskState::kFailed,
                        fmt::format("tag {} is not seen by the reader ({}); is it in the cell?",
                                    rf::toHex(target), fix.error().message),
                        false};
      }
      return out;
    }
    located(target, *fix);
    rf::TagEstimate est = fix->estimate;
    // Each slot is taken once per target (a hot swap applies from the next one on).
    auto planner = e.planner_ ? e.planner_() : nullptr;
    if (!planner) {
      out.halt = Halt{TaskState::kFailed,
                      "the planner slot is empty; load one (POST /v1/plugins/planner/reload)",
                      false};
      return out;
    }
    // Exploration starts from where the arm stands where its camera looks at the workspace
    // (the paper's trials start from such a pose; its first frame is the initial observation);
    // from home otherwise.
    if (auto q = currentQ();
        !q || !looksAtWorkspace(*e.robot_, *q, e.config_.home_q, e.config_.workspace_W,
                                e.config_.table_height_m)) {
      if (auto h = goHome(); h && !h->contact) {
        out.halt = h;
        return out;
      }
    }

    auto map = mapping::WorldMap::create(e.config_.map);
    if (!map) {
      out.halt = Halt{TaskState::kFailed, "world map: " + map.error().message, false};
      return out;
    }
    int episode_step = 0;
    // This target's grasps that lifted nothing since the scene last changed (GraspRequest::failed).
    std::vector<plugin::TriedGrasp> failed_grasps;
    std::string last_refusal;  // the grasp policy's last "no safe grasp from here"
    // Grasp views turn a quarter about the target after each refusal and each grasp that got
    // nothing out (from the same view the policy would see the same); after a lift the scene
    // changed and the view stays.
    int view_turn = 0;
    // A grasp that got nothing out goes on the record, and the next view turns.
    const auto gotNothing = [&](const plugin::TriedGrasp& t) {
      failed_grasps.push_back(t);
      ++view_turn;
    };
    std::optional<Pose> last_view;  // the tcp where the latest grasp decision's frame was taken
    while (out.attempts < spec.max_grasp_attempts) {
      // Exploration (RF-visual servoing) until the planner's stop test fires.
      enter(Phase::kExploring);
      std::optional<Leg> servoing(std::in_place, *this, &TravelBreakdown::exploring_m);
      std::vector<hw::RgbdFrame> frames;
      int stuck = 0;
      for (int step = 0; step < e.config_.max_servo_steps; ++step) {
        if (auto h = checkCancel()) {
          out.halt = h;
          return out;
        }
        JointVector q_now;
        auto frame = capture(q_now);
        if (!frame) {
          out.halt = frame.error();
          return out;
        }
        const JointVector* q = &q_now;
        const Pose T_W_C = frame->T_W_C;
        if (auto ok = map->integrate(*frame, T_W_C); !ok) {
          out.halt = Halt{TaskState::kFailed, "map integration: " + ok.error().message, false};
          return out;
        }
        frames.push_back(*frame);
        if (frames.size() > 4) frames.erase(frames.begin());
        if (step > 0 && step % 4 == 0) {
          relocalize(target, est);
        }
        mapping::SnapshotInputs in;
        in.q = *q;
        in.T_W_C = T_W_C;
        in.intrinsics = frame->intrinsics;
        in.tag = belief(est);
        auto snap = mapping::makeWorldSnapshot(*map, in);
        if (!snap) {
          out.halt = Halt{TaskState::kFailed, "world snapshot: " + snap.error().message, false};
          return out;
        }
        plugin::PlanRequest req;
        req.snapshot = &*snap;
        req.episode_step = episode_step++;
        req.explored_m = report.exploration_m;
        req.cancel = &cancel;
        if (e.config_.target_color) {
          req.target_color_pixels =
              countColorPixels(*frame, *e.config_.target_color, e.config_.target_color_tolerance);
        }
        const plugin::PlanResult plan = planner->plan(req);
        event("planner_step",
              fmt::format("{{\"step\": {}, \"outcome\": \"{}\", \"termination\": \"{}\", "
                          "\"cost\": {:.6g}, \"solve_s\": {:.3f}, \"visible_fraction\": {:.3f}}}",
                          step, plugin::toString(plan.outcome),
                          plugin::toString(plan.termination), plan.cost, plan.solve_time_s,
                          snap->tag_visible_fraction));
        if (plan.outcome == plugin::PlanOutcome::kTerminated) break;
        if (plan.outcome == plugin::PlanOutcome::kCanceled) {
          out.halt = Halt{TaskState::kCanceled, "canceled by request", false};
          return out;
        }
        if (plan.outcome == plugin::PlanOutcome::kFailed) {
          out.halt = Halt{TaskState::kFailed, "planner: " + plan.message, false};
          return out;
        }
        // The planner's path is followed only as far as the whole arm stays clear of what the
        // map holds (none of an empty plan).
        std::string hit;
        const std::size_t clear =
            clearPrefix(*e.robot_, *q, plan.waypoints, *snap->clearance, snap->workspace_W, &hit);
        if (clear < plan.waypoints.size()) {
          event("planner_path_cut",
                fmt::format("{{\"step\": {}, \"waypoints\": {}, \"kept\": {}, \"link\": \"{}\"}}",
                            step, plan.waypoints.size(), clear, jsonEscape(hit)));
        }
        if (clear == 0) {
          // No plan, or one that meets something at once: the planner cannot improve, and
          // after three such steps the engine grasps from here (declutter).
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
        traj.points.push_back({*q, 0.0});
        for (std::size_t i = 0; i < run; ++i) {
          traj.points.push_back({plan.waypoints[i], (i + 1) * e.config_.step_duration_s});
        }
        if (auto h = execute(traj)) {
          // Something the map does not hold stands on the way: grasp from here.
          if (h->contact) break;
          out.halt = h;
          return out;
        }
        if (report.exploration_m > spec.max_exploration_m) {
          out.halt = Halt{TaskState::kFailed,
                          fmt::format("exploration limit reached: {:.2f} m travelled (limit "
                                      "{:.2f} m) without a verified grasp",
                                      report.exploration_m, spec.max_exploration_m),
                          false};
          return out;
        }
      }
      servoing.reset();

      // Grasping: heightmaps from the latest frames, the policy picks one grasp.
      enter(Phase::kGrasping);
      auto policy = e.grasp_policy_ ? e.grasp_policy_() : nullptr;
      if (!policy) {
        out.halt = Halt{TaskState::kFailed,
                        "the grasp_policy slot is empty; load one (POST "
                        "/v1/plugins/grasp_policy/reload)",
                        false};
        return out;
      }
      if (e.config_.grasp_view_height_m > 0.0) {
        // The RF policy looks where the tag is; the colour baseline where it sees the colour
        // (no RF), and from where exploration ended when it sees none.
        std::optional<Vec3> look_at = est.p_W;
        if (e.config_.target_color) {
          look_at = frames.empty() ? std::nullopt
                                   : colorCentroid(frames.back(), *e.config_.target_color,
                                                   e.config_.target_color_tolerance);
        }
        if (look_at) {
          if (auto h = moveToGraspView(*look_at, view_turn)) {
            if (h->cell_fault || h->state == TaskState::kCanceled) {
              out.halt = during("the move to the grasp view", *h);
              return out;
            }
            event("grasp_view_unreachable", fmt::format("{{\"why\": \"{}\"}}", jsonEscape(h->reason)));
          }
        }
      }
      // A frame from where the arm stands joins the decision's frames (the attempt returns
      // there after), and the heightmaps are built again from them all.
      const auto frameHere = [&]() -> std::optional<Halt> {
        JointVector q_now;
        auto frame = capture(q_now);
        if (!frame) return frame.error();
        last_view = e.robot_->tcpPose(q_now);
        frames.push_back(*std::move(frame));
        return std::nullopt;
      };
      vision::Heightmaps maps;
      const auto mapFrames = [&]() -> std::optional<Halt> {
        auto built = vision::buildHeightmaps(frames, vision::HeightmapSpec::tableWorkspace());
        if (!built) return Halt{TaskState::kFailed, "heightmaps: " + built.error().message, false};
        maps = *std::move(built);
        return std::nullopt;
      };
      if (auto h = frameHere()) {
        out.halt = h;
        return out;
      }
      if (e.config_.grasp_view_height_m > 0.0) {
        const Vec3 c = frames.back().T_W_C.translation();
        event("grasp_view",
              fmt::format("{{\"camera_p_W\": [{:.4f}, {:.4f}, {:.4f}], \"tcp_yaw\": {:.3f}}}",
                          c.x(), c.y(), c.z(), yawOf(*last_view)));
      }
      if (auto h = mapFrames()) {
        out.halt = h;
        return out;
      }
      plugin::GraspRequest greq;
      greq.maps = &maps;
      greq.surroundings = &seen.map();
      greq.tag = belief(est);
      greq.target_color = e.config_.target_color;
      greq.gripper_max_width_m = e.dev_.gripper.maxWidth_m();
      greq.cancel = &cancel;
      greq.failed = failed_grasps;
      auto decision = policy->decide(greq);
      if (decision && e.config_.grasp_view_height_m > 0.0 && e.config_.grasp_site_view_m > 0.0) {
        const Vec3 camera = frames.back().T_W_C.translation();
        const double off_m = (decision->p_W - camera).head<2>().norm();
        if (off_m > e.config_.grasp_site_view_m) {
          // Decided from cells seen at a slant: look at the grasp's site from above first.
          if (auto h = moveToGraspView(decision->p_W, 0)) {
            if (h->cell_fault || h->state == TaskState::kCanceled) {
              out.halt = during("the move to the grasp's site", *h);
              return out;
            }
            event("grasp_view_unreachable",
                  fmt::format("{{\"why\": \"{}\"}}", jsonEscape(h->reason)));
          } else {
            if (auto h2 = frameHere()) {
              out.halt = h2;
              return out;
            }
            const Vec3 c = frames.back().T_W_C.translation();
            event("grasp_site_view",
                  fmt::format("{{\"camera_p_W\": [{:.4f}, {:.4f}, {:.4f}], \"site_p_W\": [{:.4f}, "
                              "{:.4f}, {:.4f}], \"off_m\": {:.3f}}}",
                              c.x(), c.y(), c.z(), decision->p_W.x(), decision->p_W.y(),
                              decision->p_W.z(), off_m));
            if (auto h3 = mapFrames()) {
              out.halt = h3;
              return out;
            }
            decision = policy->decide(greq);
          }
        }
      }
      if (!decision && decision.error().code == ErrorCode::kUnreachable) {
        // No safe grasp from this view: it counts as an attempt (nothing is executed), and the
        // task goes back to localizing and exploring, which moves the camera and the RF
        // estimate, instead of failing here.
        ++out.attempts;
        ++view_turn;
        last_refusal = decision.error().message;
        event("grasp_refused", fmt::format("{{\"attempt\": {}, \"why\": \"{}\"}}",
                                           out.attempts, jsonEscape(last_refusal)));
        if (out.attempts >= spec.max_grasp_attempts) break;
        map->reset();
        enter(Phase::kLocalizing);
        relocalize(target, est);
        continue;
      }
      if (!decision) {
        out.halt = Halt{TaskState::kFailed, "grasp policy: " + decision.error().message, false};
        return out;
      }
      const geometry::Lean lean{decision->tilt_rad, decision->pitch_rad};
      if (!std::isfinite(lean.tilt_rad) || !std::isfinite(lean.pitch_rad) ||
          geometry::leanAngle(lean) > plugin::kMaxGraspTilt_rad + 1e-9) {
        out.halt = Halt{TaskState::kFailed,
                        fmt::format("grasp policy: its grasp leans {:.3f} rad from the vertical "
                                    "(tilt_rad {}, pitch_rad {}); the engine executes leans of "
                                    "at most {} rad",
                                    geometry::leanAngle(lean), lean.tilt_rad, lean.pitch_rad,
                                    plugin::kMaxGraspTilt_rad),
                        false};
        return out;
      }
      ++out.attempts;
      ++report.grasp_attempts;
      Vec3 p = decision->p_W;
      p.z() = std::max(p.z(), e.config_.table_height_m + 0.008);
      const double yaw = decision->yaw_rad;
      event("grasp_attempt",
            fmt::format("{{\"attempt\": {}, \"p_W\": [{:.4f}, {:.4f}, {:.4f}], \"yaw\": {:.3f}, "
                        "\"tilt\": {:.3f}, \"pitch\": {:.3f}, \"q_value\": {:.4f}}}",
                        out.attempts, p.x(), p.y(), p.z(), yaw, lean.tilt_rad, lean.pitch_rad,
                        decision->q_value));
      const double reach = vision::connectedReach(maps, p, kHeldSurfaceDrop_m, kHeldRadiusMax_m);
      auto result = graspAt(p, yaw, lean, reach);
      if (result.halt) {
        out.halt = result.halt;
        return out;
      }
      if (result.note.empty()) {
        ++report.grasps_lifted;
        // Something rose: the scene changed, and what lifted nothing may lift something now;
        // what proved immovable (a fixed bin's rim) stays so, and its record is kept.
        std::erase_if(failed_grasps, [](const plugin::TriedGrasp& t) { return !t.immovable; });
        // Verify by RF which tag (if any) rose with the gripper.
        enter(Phase::kVerifying);
        std::optional<hw::Epc> held;
        // A tag that rose with the gripper further from the fingers than a held item's can be:
        // in or under what the fingers closed on (the box it lies in). So is one that rose as
        // a held item's would, when the fingers hold a wall (narrower than any item): the box's
        // wall beside the target in it.
        std::optional<hw::Epc> along;
        const bool wall_held = result.grip_width_m < kThinnestItem_m;
        std::vector<hw::Epc> candidates{target};
        for (const auto& a : also) {
          if (!placed_epcs.contains(rf::toHex(a))) candidates.push_back(a);
        }
        for (const auto& c : candidates) {
          std::vector<rf::HeldCycle> cycles;
          for (const auto& hc : result.cycles) {
            rf::HeldCycle mine{{}, hc.T_W_E};
            for (const auto& r : hc.reads) {
              if (r.epc == c) mine.reads.push_back(r);
            }
            if (!mine.reads.empty()) cycles.push_back(std::move(mine));
          }
          if (cycles.size() < 2) continue;
          auto v = e.localizer_.verifyHeld(cycles, e.config_.verification);
          if (v && v->in_hand && !wall_held) {
            held = c;
            break;
          }
          if (!along && v && v->in_hand) {
            along = c;
          } else if (!along) {
            rf::GraspVerificationConfig wide = e.config_.verification;
            wide.hold_volume_E = heldVolume_E();
            if (auto w = e.localizer_.verifyHeld(cycles, wide); w && w->in_hand) along = c;
          }
        }
        if (held) {
          ++report.grasp_successes;
          if (*held == target) {
            target_grasped = true;
            report.traveled_until_grasp_m = report.traveled_m;
          }
          event("grasp_success", fmt::format("{{\"epc\": \"{}\", \"attempt\": {}}}",
                                             rf::toHex(*held), out.attempts));
          enter(Phase::kPlacing);
          if (auto h = place(*held)) {
            out.halt = h;
            return out;
          }
          // The tag is located where it was put (the paper's sort ends once every target is
          // located in the bin): what came up may have been the box the tag lay in, and a tag
          // can fall out of it, or off the rim, on the way. Where the reader does not hear it
          // now (a metal bin), the drop stands.
          auto there = localize(*held);
          if (there) located(*held, *there);
          if (there && !atGoal(there->estimate, goal, kPlaceSigmas)) {
            event("place_missed",
                  fmt::format("{{\"epc\": \"{}\", \"attempt\": {}, \"p_W\": [{:.4f}, {:.4f}, "
                              "{:.4f}], \"goal\": \"{}\"}}",
                              rf::toHex(*held), out.attempts, there->estimate.p_W.x(),
                              there->estimate.p_W.y(), there->estimate.p_W.z(),
                              jsonEscape(goal.name)));
            if (*held == target) {
              target_grasped = false;
              est = there->estimate;
            }
            // The scene changed where it fell: map afresh, and search again from here.
            failed_grasps.clear();
            map->reset();
            continue;
          }
          placed_epcs.insert(rf::toHex(*held));
          if (*held == target) {
            out.placed = true;
            return out;
          }
          // Another item of the sort: placed too; the target is still to be found.
        } else if (along) {
          // What came up carries a tag the task wants, though not between the fingers (the box
          // it lies in): set aside, it would take the tag with it and may lose it on the way.
          // It goes back where it was, and no grasp is tried on it again (immovable).
          event("lifted_with_other", fmt::format("{{\"epc\": \"{}\", \"attempt\": {}}}",
                                                 rf::toHex(*along), out.attempts));
          enter(Phase::kPlacing);
          if (auto back = putBack(p, yaw, lean)) {
            out.halt = back;
            return out;
          }
          gotNothing({decision->p_W, yaw, true});
        } else {
          // Something else came up: put it aside, never into the target bin.
          event("grasped_other", fmt::format("{{\"attempt\": {}}}", out.attempts));
          enter(Phase::kPlacing);
          if (auto h = setAside(est.p_W)) {
            if (h->cell_fault || h->state == TaskState::kCanceled) {
              out.halt = h;
              return out;
            }
            // Nowhere it can be carried: back where it was lifted from, and another grasp.
            event("set_aside_failed", fmt::format("{{\"attempt\": {}, \"why\": \"{}\"}}",
                                                  out.attempts, jsonEscape(h->reason)));
            if (auto back = putBack(p, yaw, lean)) {
              out.halt = back;
              return out;
            }
            gotNothing({decision->p_W, yaw});
          }
        }
      } else {
        gotNothing({decision->p_W, yaw, result.immovable});
        event("grasp_failed", fmt::format("{{\"attempt\": {}, \"why\": \"{}\"}}", out.attempts,
                                          jsonEscape(result.note)));
      }
      if (auto h = backToView(last_view); h && !h->contact) {
        out.halt = h;
        return out;
      }
      // The scene changed: map afresh and re-localize (the target may have moved).
      map->reset();
      enter(Phase::kLocalizing);
      relocalize(target, est);
    }
    out.reason = fmt::format("grasp limit reached: {} attempts without a verified grasp of {}",
                             out.attempts, rf::toHex(target));
    if (!last_refusal.empty()) out.reason += "; the grasp policy last said: " + last_refusal;
    return out;
  }

  struct GraspResult {
    std::optional<Halt> halt;
    std::string note;  ///< non-empty: nothing held (why)
    bool immovable = false;  ///< the lift was stopped: the fingers closed on something fixed
    std::vector<rf::HeldCycle> cycles;
    double grip_width_m = 0.0;  ///< the fingers' opening on what they hold
  };

  static constexpr const char* kLiftResisted =
      "the lift met resistance: the fingers held or caught on something that does not come up "
      "(a wall or a rim)";

  // Approach from above, descend, close, lift with RF read cycles for verification, the tool
  // leaning by `lean` (GraspDecision::tilt_rad, pitch_rad). What does not come
  // up, or a lift out of reach, is let go of: a failed attempt, not the end of the task.
  // `reach`: how far what the fingers close on may span from them (vision::connectedReach).
  GraspResult graspAt(const Vec3& p, double yaw, const geometry::Lean& lean, double reach) {
    const Leg leg(*this, &TravelBreakdown::grasping_m);
    GraspResult g;
    auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
    if (!opened) {
      g.halt = faultHalt("gripper fault", opened.error());
      return g;
    }
    // The approach and the retreat run along the tool's axis (vertical unless the grasp leans):
    // the arm arrives upright above that line, leans there, and goes down it.
    const Pose grasp = graspPose(p, yaw, lean);
    const Pose over = geometry::backAlongTool(grasp, e.config_.approach_height_m);
    const bool leaning = lean.tilt_rad != 0.0 || lean.pitch_rad != 0.0;
    // Where the tool leans: at the approach point, or higher up its line where the turn there
    // would meet what was seen (as at the approach point where none is clear).
    Pose lean_at = over;
    if (leaning) {
      auto q = currentQ();
      if (!q) {
        g.halt = faultHalt("arm did not report its joint state", q.error());
        return g;
      }
      for (int k = 0; k <= kLeanRaises; ++k) {
        const Pose at =
            geometry::backAlongTool(grasp, e.config_.approach_height_m + k * kLeanRaise_m);
        if (turnClears(*e.robot_, seen, e.config_.table_height_m, at, yaw, *q, elbowSide(),
                       kLeanChecks, kLeanMargin_m)) {
          lean_at = at;
          break;
        }
      }
    }
    if (auto h = carryTo(lean_at.translation(), yaw)) {
      if (h->cell_fault || h->state == TaskState::kCanceled) {
        g.halt = during("the approach to the grasp", *h);
      } else {
        // Out of reach, or a contact backed out of: a failed attempt, not the end of the task.
        g.note = during("the approach to the grasp", *h).reason;
      }
      return g;
    }
    if (leaning) {
      if (auto h = moveLinear(lean_at, false, nullptr, 6)) {
        if (h->cell_fault || h->state == TaskState::kCanceled) {
          g.halt = during("the lean over the grasp", *h);
        } else {
          g.note = during("the lean over the grasp", *h).reason;
        }
        return g;
      }
    }
    bool contact = false;
    if (auto h = moveLinear(grasp, true, &contact)) {
      if (h->cell_fault || h->state == TaskState::kCanceled) {
        g.halt = during("the descent to the grasp", *h);
      } else {
        g.note = "the descent is out of reach: " + h->reason;
      }
      return g;
    }
    if (contact) {
      // Back out along the way in, tolerating the contact that stopped the descent: the
      // gripper or the camera may still touch what it met, and a protective stop on the way
      // out is cleared like the one on the way in.
      g.note = fmt::format("the fingers hit something on the way down ({})", last_contact);
      if (auto h = moveLinear(over, true)) {
        g.halt = during("the retreat from the grasp", *h);
      }
      return g;
    }
    auto closed = e.dev_.gripper.close(e.config_.grip_force_n, e.config_.grip_speed_m_s);
    if (!closed) {
      g.halt = faultHalt("gripper fault", closed.error());
      return g;
    }
    // Lift in steps, reading at each so that the tag's motion can be compared with the tcp's.
    // A stop on the way up means the fingers hold something that does not come (a bin's or a
    // box's wall) or caught on one: let go and back out, a failed attempt.
    const auto letGo = [&](std::string why) {
      g.note = std::move(why);
      auto released = e.dev_.gripper.open(e.config_.grip_speed_m_s);
      if (!released) {
        g.halt = faultHalt("gripper fault", released.error());
        return g;
      }
      if (auto h = moveLinear(over, true)) {
        g.halt = during("the retreat from the grasp", *h);
      }
      return g;
    };
    // Up to z: nothing when the tcp got there, else how the grasp ends.
    const auto liftTo = [&](double z, int steps) -> std::optional<GraspResult> {
      if (auto h = moveLinear(graspPose(Vec3(p.x(), p.y(), z), yaw, lean), true, &contact, steps)) {
        if (h->cell_fault || h->state == TaskState::kCanceled) {
          g.halt = during("the lift", *h);
          return g;
        }
        return letGo("the lift is out of reach: " + h->reason);
      }
      if (!contact) return std::nullopt;
      g.immovable = true;
      return letGo(kLiftResisted);
    };
    const int n = std::max(2, e.config_.verification_cycles);
    const double z0 = p.z();
    for (int k = 0; k < n; ++k) {
      if (k > 0) {
        if (auto end = liftTo(z0 + e.config_.verification_step_m * k, 4)) return *end;
      }
      auto reads = read(e.config_.verification_cycle_s);
      if (!reads) {
        g.halt = faultHalt("RF reader without reads", reads.error());
        return g;
      }
      auto q = currentQ();
      if (!q) {
        g.halt = faultHalt("arm did not report its joint state", q.error());
        return g;
      }
      // The tcp's frame upright, whatever the lean: the volume where a held tag may be stands
      // over the fingers as what they hold stands on the table (the lift turns nothing).
      const Pose tcp = e.robot_->tcpPose(*q);
      g.cycles.push_back({*reads, topDownPose(tcp.translation(), yawOf(tcp))});
    }
    // Up to the lift height, or as near it as the arm reaches here (the carry goes on from
    // there, as high as it needs and can).
    const double z_lifted = z0 + e.config_.verification_step_m * (n - 1);
    double z1 = std::max(e.config_.lift_height_m, z0 + e.config_.verification_step_m * n);
    if (auto q_lifted = currentQ()) {
      while (z1 > z_lifted + 0.02 && !ik(graspPose(Vec3(p.x(), p.y(), z1), yaw, lean), *q_lifted)) {
        z1 -= 0.02;
      }
    }
    if (auto end = liftTo(z1, 6)) return *end;
    auto state = e.dev_.gripper.state();
    if (!state) {
      g.halt = faultHalt("gripper fault", state.error());
      return g;
    }
    if (!state->object_detected) {
      g.note = "the gripper closed on nothing";
    } else {
      g.grip_width_m = state->width_m;
      held_hang_m = std::max(0.0, z0 - e.config_.table_height_m);
      held_radius_m = std::clamp(reach + kHeldRadiusMargin_m, kHeldRadiusMin_m, kHeldRadiusMax_m);
    }
    return g;
  }

  // Moves the tcp (pointing down, ending at `yaw`) to `p` over the top: straight up, across
  // along a crossing (crossWay) and straight down to `p`, so that the gripper and what it holds
  // clear the occluders and bins on the way (a joint-space move could sweep them through a
  // wall). Where no way over is within the arm's reach, a halt without a fault, and the arm
  // has not moved.
  //
  // Where part of the way was never seen, what is there counts as tall as the tallest thing
  // seen (heightUnder), and where the gripper put something down, as tall as it may be; when
  // that puts the crossing out of reach with something held, the arm first looks along the way
  // (lookAlongTheWay), up to kWayLooks times, and plans again.
  std::optional<Halt> carryTo(const Vec3& p, double yaw = 0.0) {
    for (int look = 0;; ++look) {
      auto q = currentQ();
      if (!q) return faultHalt("arm did not report its joint state", q.error());
      const Pose now = e.robot_->tcpPose(*q);
      Crossing way = crossWay(now.translation(), yawOf(now), p, yaw, *q);
      if (way.ok) {
        if (auto h = moveLinear(way.poses.front(), false, nullptr, 6)) return h;
        if (way.poses.size() > 1) {
          if (auto h = movePath(std::span(way.poses).subspan(1), false, nullptr, 3)) return h;
        }
        return moveLinear(topDownPose(p, yaw), false, nullptr, 6);
      }
      if (held_hang_m <= 0.0) {
        return Halt{TaskState::kFailed,
                    fmt::format("no way over what stands between the tcp and [{:.3f} {:.3f} "
                                "{:.3f}] is within the arm's reach: at [{:.3f} {:.3f}] the cell "
                                "rises to {:.2f} m, so the fingers must pass there at {:.2f} m",
                                p.x(), p.y(), p.z(), way.short_at.x(), way.short_at.y(),
                                way.short_height_m, way.short_need_m),
                    false};
      }
      const auto corridor = seen.along(now.translation(), p, heldRadius());
      if (corridor.unseen + corridor.marked > 0 && look < kWayLooks) {
        auto looked = lookAlongTheWay(p);
        if (!looked) return looked.error();
        if (*looked) continue;
      }
      return Halt{
          TaskState::kFailed,
          fmt::format("cannot carry what the gripper holds to [{:.3f} {:.3f} {:.3f}]: it "
                      "may hang {:.2f} m below the fingers and at [{:.3f} {:.3f}] the "
                      "cell rises to {:.2f} m{}, so the tcp must cross there at {:.2f} m, "
                      "out of the arm's reach",
                      p.x(), p.y(), p.z(), held_hang_m, way.short_at.x(), way.short_at.y(),
                      way.short_height_m, way.short_unknown ? " (as far as it is known)" : "",
                      way.short_need_m),
          false};
    }
  }

  // The way over the top from the tcp at `from` to above `to` (crossing.hpp), for the gripper
  // and what it holds now.
  Crossing crossWay(const Vec3& from, double yaw_from, const Vec3& to, double yaw_to,
                    const JointVector& q) const {
    CrossingSpec way;
    way.table_height_m = e.config_.table_height_m;
    way.carry_height_m = e.config_.carry_height_m;
    way.radius_m = heldRadius();
    way.hang_m = std::max(0.0, held_hang_m);
    way.clearance_m = kCarryClearance_m;
    way.hang_tilt = kHangTilt;
    way.max_joint_step_rad = kMaxArmJointStep_rad;
    way.max_turn_step_rad = kMaxTurnStep_rad;
    way.elbow = elbowSide();
    return engine::crossWay(*e.robot_, seen, way, from, yaw_from, to, yaw_to, q);
  }

  // With something held and part of the way to `p` never seen (or only guessed, where the
  // gripper put something down): rises as high as the arm reaches above where the tcp is and
  // takes a frame; turns the camera toward `p` there and takes another, where what is held
  // clears what stands around it; then goes as far toward `p` at that height as the seen way
  // allows and takes a third. True when less of the way is unknown afterwards (plan again),
  // false when nothing changed; a halt for a fault or a stop.
  std::expected<bool, Halt> lookAlongTheWay(const Vec3& p) {
    auto q = currentQ();
    if (!q) return std::unexpected(faultHalt("arm did not report its joint state", q.error()));
    const Pose now = e.robot_->tcpPose(*q);
    const Vec3 from = now.translation();
    const double radius = heldRadius();
    const auto unknown = [&](const Vec3& a) {
      const auto way = seen.along(a, p, radius);
      return way.unseen + way.marked;
    };
    const int unknown_before = unknown(from);
    // The yaw that puts the camera furthest toward p.
    const Vec3 t_E_C = (now.inverse() * e.robot_->cameraPose(*q)).translation();
    const Eigen::Vector2d toward = (p - from).head<2>();
    double facing = yawOf(now), best = -1e9;
    for (int k = 0; k < 16; ++k) {
      const double y = -kPi + k * kPi / 8;
      const double along = (topDownPose(Vec3::Zero(), y).linear() * t_E_C).head<2>().dot(toward);
      if (along > best) {
        best = along;
        facing = y;
      }
    }
    std::optional<double> height;
    for (double z =
             std::max(e.config_.carry_height_m, heldCarryHeight(seen.along(from, p, radius), true));
         z >= from.z() - 1e-9; z -= 0.05) {
      if (ik(topDownPose(Vec3(from.x(), from.y(), z), yawOf(now)), *q)) {
        height = z;
        break;
      }
    }
    if (!height) return false;
    event("carry_look",
          fmt::format("{{\"from\": [{:.3f}, {:.3f}, {:.3f}], \"to\": [{:.3f}, "
                      "{:.3f}, {:.3f}], \"unknown_cells\": {}}}",
                      from.x(), from.y(), *height, p.x(), p.y(), p.z(), unknown_before));
    const Vec3 top(from.x(), from.y(), *height);
    if (auto h = moveLinear(topDownPose(top, yawOf(now)), false, nullptr, 6))
      return std::unexpected(*h);
    JointVector q_now;
    if (auto frame = capture(q_now); !frame) return std::unexpected(frame.error());
    // Turning swings what is held around the tcp: only where it clears what stands there.
    double yaw = yawOf(now);
    if (heldCarryHeight(seen.along(from, from, radius), false) <= *height &&
        ik(topDownPose(top, facing), q_now)) {
      if (auto h = moveLinear(topDownPose(top, facing), false, nullptr, 8))
        return std::unexpected(*h);
      if (auto frame = capture(q_now); !frame) return std::unexpected(frame.error());
      yaw = facing;
    }
    // As far along the way as it is seen and clear at this height, and another look from there.
    for (double s = 1.0; s >= 0.1 - 1e-9; s -= 0.1) {
      const Vec3 stop = top + s * (Vec3(p.x(), p.y(), *height) - top);
      if ((stop - top).head<2>().norm() < 0.05) break;
      const auto way = seen.along(top, stop, radius);
      if (way.unseen + way.marked > 0 || heldCarryHeight(way, false) > *height) continue;
      if (!ik(topDownPose(stop, yaw), q_now)) continue;
      if (auto h = moveLinear(topDownPose(stop, yaw), false, nullptr, 12))
        return std::unexpected(*h);
      if (auto frame = capture(q_now); !frame) return std::unexpected(frame.error());
      break;
    }
    return unknown(e.robot_->tcpPose(q_now).translation()) < unknown_before;
  }

  // How far what the gripper holds may reach sideways from the fingers: the surface it was
  // grasped on as the grasp's heightmaps showed it (an open box held by one wall spans its whole
  // width from the fingers), kHeldRadiusMin_m with empty fingers.
  double heldRadius() const { return held_hang_m > 0.0 ? held_radius_m : kHeldRadiusMin_m; }

  // Where in the tcp frame (z down, along the fingers) a tag may be that rose with what the
  // gripper holds: as far sideways as that reaches and down to the table under the grasp.
  geometry::Aabb heldVolume_E() const {
    const geometry::Aabb& fingers = e.config_.verification.hold_volume_E;
    const double r = std::max(heldRadius(), fingers.max.x());
    return {{-r, -r, fingers.min.z()},
            {r, r, std::max(fingers.max.z(), held_hang_m + kHeldVolumeBelow_m)}};
  }

  // The height above the table of what stands in `area`: the highest seen there, or, where some
  // of it was never seen, the highest seen anywhere (what was not seen may be as tall), unless
  // the rays that passed over those cells bound them lower.
  double heightUnder(const vision::ElevationMemory::Area& area) const {
    double top = area.max_height_m;
    if (area.unseen > 0) {
      top = std::max(top, std::min(static_cast<double>(seen.maxHeight()),
                                   static_cast<double>(area.unseen_bound_m)));
    }
    return top;
  }

  // The tcp height at which what the gripper holds clears `area` (the way it is carried), with
  // the margin for its tilt or without: 0 with empty fingers.
  double heldCarryHeight(const vision::ElevationMemory::Area& area, bool tilt) const {
    if (held_hang_m <= 0.0) return 0.0;
    return e.config_.table_height_m + heightUnder(area) +
           (tilt ? 1.0 + kHangTilt : 1.0) * held_hang_m + kCarryClearance_m;
  }

  // The camera straight above `p`, looking down, grasp_view_height_m above the table or lower
  // where the arm cannot reach; the tcp beside it at the camera's offset. The first view puts
  // the camera beyond the tcp as seen from the arm's base (the arm reaches no further over the
  // scene than the camera looks). With `turn` > 0 (one per refusal or grasp that got nothing
  // out) the tcp turns a quarter turn each about `p` and the camera moves kViewShift_m off `p`
  // on its side, so that it sees down past another side of the walls around the target
  // (further turns where that one is out of reach; the camera straight above the target again
  // where no shifted view is). Nothing reachable: a halt without a fault.
  std::optional<Halt> moveToGraspView(const Vec3& p, int turn) {
    const Leg leg(*this, &TravelBreakdown::grasp_view_m);
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    const Vec3 t_E_C = (e.robot_->tcpPose(*q).inverse() * e.robot_->cameraPose(*q)).translation();
    const Vec3 outward = p - e.robot_->basePose().translation();
    double yaw0 = 0.0, best = -1e9;
    for (int k = 0; k < 16; ++k) {
      const double yaw = -kPi + k * kPi / 8;
      const Vec3 offset = topDownPose(Vec3::Zero(), yaw).linear() * t_E_C;
      const double along = offset.head<2>().dot(outward.head<2>());
      if (along > best) {
        best = along;
        yaw0 = yaw;
      }
    }
    const double floor_m = e.config_.table_height_m + 0.3;
    for (const double shift_m : {turn > 0 ? kViewShift_m : 0.0, 0.0}) {
      for (double h = e.config_.table_height_m + e.config_.grasp_view_height_m;
           h >= floor_m - 1e-9; h -= 0.05) {
        for (int j = 0; j < 4; ++j) {
          const double yaw = std::remainder(yaw0 + (turn + j) * kPi / 2, 2 * kPi);
          const Vec3 offset = topDownPose(Vec3::Zero(), yaw).linear() * t_E_C;
          // After a refusal the camera also moves off the target, away from the tcp: it looks
          // down past another side of what stands around the target.
          Vec3 shift = Vec3::Zero();
          if (offset.head<2>().norm() > 1e-6) {
            shift.head<2>() = shift_m * offset.head<2>().normalized();
          }
          const Vec3 tcp = Vec3(p.x(), p.y(), h) + shift - offset;
          // Low views (far out, where the arm reaches no higher) can put the fingers on a
          // bin's rim: the arm there must stand clear of what was seen.
          auto q_view = ik(topDownPose(tcp, yaw), *q);
          if (!q_view || !armClears(*e.robot_, seen, e.config_.table_height_m, *q_view,
                                    kViewMargin_m, false)) {
            continue;
          }
          const Pose now = e.robot_->tcpPose(*q);
          if (!crossWay(now.translation(), yawOf(now), tcp, yaw, *q).ok) continue;
          return carryTo(tcp, yaw);
        }
      }
      if (shift_m == 0.0) break;  // the straight view was the first and only one
    }
    return Halt{TaskState::kFailed,
                fmt::format("no view straight above [{:.3f} {:.3f} {:.3f}] is within the arm's "
                            "reach over what stands around it; deciding from the current view",
                            p.x(), p.y(), p.z()),
                false};
  }

  // After a grasp attempt, back over the top to where its decision's frame was taken (`view`),
  // the next exploration's start: it looked at the target, and it lies nearer the next view
  // than home does. Home where there is no such view or no way there.
  std::optional<Halt> backToView(const std::optional<Pose>& view) {
    const Leg leg(*this, &TravelBreakdown::grasp_view_m);
    if (view) {
      auto h = carryTo(view->translation(), yawOf(*view));
      if (!h) return std::nullopt;
      if (h->cell_fault || h->state == TaskState::kCanceled) {
        return during("the return to the grasp view", *h);
      }
    }
    return goHome();
  }

  // Home over the top: the tcp up to the carry height and across to above home's position
  // (carryTo), then the joint move into the home configuration. A joint-space move straight
  // from a grasp pose among walls could sweep the arm through them.
  std::optional<Halt> goHome() {
    const Leg leg(*this, &TravelBreakdown::home_m);
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    if ((e.config_.home_q - *q).cwiseAbs().maxCoeff() < 1e-6) return std::nullopt;
    const Pose home = e.robot_->tcpPose(e.config_.home_q);
    if (auto h = carryTo(home.translation(), yawOf(home))) {
      if (h->cell_fault || h->state == TaskState::kCanceled) return during("the return home", *h);
      // No way over the top within reach from here: straight up as far as the arm reaches
      // first, where the joint move home sweeps above more of what stands around.
      q = currentQ();
      if (!q) return faultHalt("arm did not report its joint state", q.error());
      const Pose now = e.robot_->tcpPose(*q);
      for (double z = std::max(e.config_.carry_height_m, now.translation().z());
           z > now.translation().z() + 0.02; z -= 0.02) {
        const Pose up =
            topDownPose(Vec3(now.translation().x(), now.translation().y(), z), yawOf(now));
        if (!ik(up, *q)) continue;
        if (auto hu = moveLinear(up, false, nullptr, 6)) {
          if (hu->cell_fault || hu->state == TaskState::kCanceled) {
            return during("the return home", *hu);
          }
        }
        break;
      }
    }
    if (auto h = moveJoints(e.config_.home_q)) return during("the return home", *h);
    return std::nullopt;
  }

  // Lowers what the gripper holds straight back to where the grasp at `p` (leaning by `lean`)
  // lifted it, lets go
  // and rises again; where a carry stopped on the way left it elsewhere, it is first carried
  // back over the spot (as far as that goes). Contact on the way down ends the descent there:
  // what it rested on may have settled.
  std::optional<Halt> putBack(const Vec3& p, double yaw, const geometry::Lean& lean) {
    const Leg leg(*this, &TravelBreakdown::set_aside_m);
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    if ((e.robot_->tcpPose(*q).translation() - p).head<2>().norm() > 0.01) {
      if (auto h = carryTo(p + Vec3(0, 0, e.config_.approach_height_m), yaw);
          h && (h->cell_fault || h->state == TaskState::kCanceled)) {
        return during("putting the item back", *h);
      }
    }
    bool contact = false;
    const Vec3 rest = p + Vec3(0, 0, kDropClearance_m);
    if (auto h = moveLinear(graspPose(rest, yaw, lean), true, &contact)) {
      return during("putting the item back", *h);
    }
    auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
    if (!opened) return faultHalt("gripper fault", opened.error());
    held_hang_m = 0.0;
    if (auto h = moveLinear(
            geometry::backAlongTool(graspPose(p, yaw, lean), e.config_.approach_height_m), true)) {
      return during("the retreat from putting the item back", *h);
    }
    return std::nullopt;
  }

  // Carries what the gripper holds to above `p` and lets go, no lower than where it clears
  // what was seen below (it may hang held_hang_m under the fingers). The memory then counts the
  // spot as occupied as high as what was let go may stand, and a frame from there corrects that
  // where the camera sees it.
  // With `unseen_as_tallest`, what was never seen there counts as tall as the tallest thing
  // seen (heightUnder): a spot chosen with parts of it unseen.
  //
  // What the gripper holds meeting something on the way (a contact backed out of) hangs lower
  // or reaches further than it seemed: the carry is planned again with kContactHang_m more
  // hang, up to kContactReplans times.
  std::optional<Halt> dropAt(const Vec3& p, bool unseen_as_tallest = false) {
    const double radius = heldRadius();
    const double under = underDrop(p, unseen_as_tallest);
    for (int replan = 0;; ++replan) {
      auto h = carryTo(releasePoint(p, under));
      if (!h) break;
      if (!h->contact || replan >= kContactReplans) return during("carrying the item", *h);
      held_hang_m += kContactHang_m;
    }
    auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
    if (!opened) return faultHalt("gripper fault", opened.error());
    seen.markOccupied(p, radius, static_cast<float>(under + std::max(held_hang_m, 0.05)));
    held_hang_m = 0.0;
    // A look from where it was let go replaces the guess with what the camera sees of it.
    JointVector q_now;
    if (auto frame = capture(q_now); !frame) return frame.error();
    return std::nullopt;
  }

  // What stands under a drop at `p`, for what is held now (dropAt).
  double underDrop(const Vec3& p, bool unseen_as_tallest) const {
    const auto area = seen.along(p, p, heldRadius());
    return unseen_as_tallest ? heightUnder(area) : area.max_height_m;
  }

  // Where what is held is let go over `p`: no lower than p, and clear of `under` by what hangs
  // from the fingers (tilted) and kDropClearance_m.
  Vec3 releasePoint(const Vec3& p, double under) const {
    return Vec3(p.x(), p.y(),
                std::max(p.z(), e.config_.table_height_m + under + (1.0 + kHangTilt) * held_hang_m +
                                    kDropClearance_m));
  }

  // Puts what the gripper holds down away from the target (at least kSetAsideAway_m from it),
  // on a spot of the workspace where the camera saw nothing standing within reach of what is
  // held: the one nearest the tcp (set_aside_nearest: the shortest carry) or else the configured
  // place first and then the spot nearest it. The configured place counts as seen (the cell's
  // layout keeps it clear); where no spot was seen whole, the nearest whose seen part is clear.
  // Spots with no way over within the arm's reach (crossWay, as the carry will go) are passed
  // over.
  std::optional<Halt> setAside(const Vec3& target_W) {
    const Leg leg(*this, &TravelBreakdown::set_aside_m);
    const double lift = e.config_.approach_height_m + 0.05;
    const Vec3 preferred = e.config_.set_aside_p_W;
    auto q = currentQ();
    if (!q) return faultHalt("arm did not report its joint state", q.error());
    const Pose now = e.robot_->tcpPose(*q);
    const Vec3 from = now.translation();
    std::vector<Vec3> spots{preferred};
    const auto& ws = e.config_.workspace_W;
    for (double x = ws.min.x() + 0.08; x <= ws.max.x() - 0.08 + 1e-9; x += 0.05) {
      for (double y = ws.min.y() + 0.08; y <= ws.max.y() - 0.08 + 1e-9; y += 0.05) {
        spots.emplace_back(x, y, preferred.z());
      }
    }
    // Nearest first: to the tcp (the shortest carry), or to the configured place, which then
    // comes first of all.
    const Vec3 near = e.config_.set_aside_nearest ? from : preferred;
    std::stable_sort(spots.begin() + (e.config_.set_aside_nearest ? 0 : 1), spots.end(),
                     [&](const Vec3& a, const Vec3& b) {
                       return (a - near).head<2>().norm() < (b - near).head<2>().norm();
                     });
    const double footprint = heldRadius() + kSetAsideMargin_m;
    for (const bool whole_seen : {true, false}) {
      for (const Vec3& spot : spots) {
        if ((spot - target_W).head<2>().norm() < kSetAsideAway_m) continue;
        if (nearBin(spot, footprint)) continue;
        const vision::ElevationMemory::Area area = seen.along(spot, spot, footprint);
        if (area.max_height_m > kFreeHeight_m) continue;
        // The configured place needs no look (the cell's layout keeps it clear); another spot
        // does, up to the shadows of a few cells.
        if (whole_seen && spot != preferred && area.unseen > area.cells / 10) continue;
        const Vec3 drop = spot + Vec3(0, 0, lift);
        const Vec3 release = releasePoint(drop, underDrop(drop, !whole_seen));
        if (!ik(topDownPose(release, 0.0), *q) ||
            !crossWay(from, yawOf(now), release, 0.0, *q).ok) {
          continue;
        }
        return setDown(drop, !whole_seen);
      }
    }
    return setDown(preferred + Vec3(0, 0, lift));  // nothing better seen: the configured place
  }

  // dropAt for setAside, and a set_aside event where it let go (an operator finds it there).
  std::optional<Halt> setDown(const Vec3& p, bool unseen_as_tallest = false) {
    auto h = dropAt(p, unseen_as_tallest);
    if (!h) {
      event("set_aside", fmt::format("{{\"p_W\": [{:.4f}, {:.4f}, {:.4f}]}}", p.x(), p.y(),
                                     e.config_.table_height_m));
    }
    return h;
  }

  // Whether a disc of `radius` about `spot` may reach one of the cell's bins (each up to
  // kBinRadius_m about its drop point), seen or not.
  bool nearBin(const Vec3& spot, double radius) const {
    for (const auto& [name, drop] : e.config_.bins) {
      if ((spot - drop).head<2>().norm() < radius + kBinRadius_m) return true;
    }
    return false;
  }

  // The bin a task names, or the cell's default where it names none.
  const std::string& binNameOf(const std::string& bin_name) const {
    return bin_name.empty() ? e.config_.default_bin : bin_name;
  }

  // Where a tag dropped into a bin is found (the bin is checked to exist before the task).
  PlaceGoal binGoalOf(const std::string& bin_name) const {
    const std::string& name = binNameOf(bin_name);
    const auto it = e.config_.bins.find(name);
    return binGoal(name, it == e.config_.bins.end() ? Vec3::Zero() : it->second, kBinRadius_m);
  }

  std::optional<Halt> placeInBin(const std::string& bin_name) {
    const Leg leg(*this, &TravelBreakdown::placing_m);
    const std::string& name = binNameOf(bin_name);
    auto it = e.config_.bins.find(name);
    if (it == e.config_.bins.end()) {
      return Halt{TaskState::kFailed,
                  name.empty() ? "no bin given and the cell has no default bin"
                               : fmt::format("no bin '{}' in this cell", name),
                  false};
    }
    return dropAt(it->second);
  }

  std::optional<Halt> placeAt(const Vec3& p) {
    const Leg leg(*this, &TravelBreakdown::placing_m);
    if (auto h = moveTo(topDownPose(p + Vec3(0, 0, e.config_.approach_height_m), 0.0))) return h;
    if (auto h = moveLinear(topDownPose(p, 0.0))) return h;
    auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
    if (!opened) return faultHalt("gripper fault", opened.error());
    held_hang_m = 0.0;
    return moveLinear(topDownPose(p + Vec3(0, 0, e.config_.approach_height_m), 0.0));
  }

  // --- task kinds ---------------------------------------------------------------------------
  std::optional<Halt> retrieve() {
    auto epc = rf::parseEpcHex(spec.epc_hex);
    if (!epc) return Halt{TaskState::kFailed, "epc: " + epc.error().message, false};
    if (spec.place_p_W && !e.config_.workspace_W.contains(*spec.place_p_W + Vec3(0, 0, 1e-3))) {
      return Halt{TaskState::kFailed, "place_position is outside the cell's workspace", false};
    }
    if (!spec.place_p_W) {
      const std::string& name = binNameOf(spec.bin);
      if (!e.config_.bins.contains(name)) {
        return Halt{TaskState::kFailed,
                    name.empty() ? "no bin given and the cell has no default bin"
                                 : fmt::format("no bin '{}' in this cell", name),
                    false};
      }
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
    if (!a.placed) return Halt{TaskState::kFailed, a.reason, false};
    // Placed: a contact on the way home after it (backed out of) does not undo that.
    if (auto h = goHome(); h && !h->contact) return h;
    return std::nullopt;
  }

  std::optional<Halt> sort() {
    if (!e.config_.bins.contains(binNameOf(spec.bin))) {
      return Halt{TaskState::kFailed, fmt::format("no bin '{}' in this cell", spec.bin), false};
    }
    enter(Phase::kLocalizing);
    auto reads = read(e.config_.localize.window_s / 2);
    if (!reads) return faultHalt("RF reader without reads", reads.error());
    const rf::Inventory inv = rf::takeInventory(*reads, e.localizer_, &e.catalog_);
    std::vector<hw::Epc> targets;
    for (const auto& item : inv.items) {
      if (item.class_name && *item.class_name == spec.class_name) targets.push_back(item.epc);
    }
    if (targets.empty()) {
      return Halt{TaskState::kFailed,
                  fmt::format("no tag of class '{}' is seen in the cell", spec.class_name), false};
    }
    event("sort_targets", fmt::format("{{\"count\": {}}}", targets.size()));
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
      return Halt{TaskState::kFailed,
                  fmt::format("{} of {} items of class '{}' could not be placed", missing.size(),
                              targets.size(), spec.class_name),
                  false};
    }
    return std::nullopt;
  }

  std::optional<Halt> inventory() {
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
    event("inventory", fmt::format("{{\"tags\": {}}}", report.inventory.size()));
    return std::nullopt;
  }
};

TaskReport MechanicalSearch::run(const TaskSpec& spec, TaskObserver& observer,
                                 const std::atomic<bool>& cancel) {
  Run r(*this, spec, observer, cancel);
  std::optional<Halt> halt;
  if (auto ok = validate(spec); !ok) {
    halt = Halt{TaskState::kFailed, ok.error().message, false};
  } else if (dev_.arm.fault().active()) {
    halt = Halt{TaskState::kFailed, "the arm is in fault (" + dev_.arm.fault().message +
                                        "); reset the cell first",
                true};
  } else {
    r.enter(Phase::kLocalizing);
    switch (spec.kind) {
      case TaskKind::kRetrieve: halt = r.retrieve(); break;
      case TaskKind::kSort: halt = r.sort(); break;
      case TaskKind::kInventory: halt = r.inventory(); break;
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
