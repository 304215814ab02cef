#include "sim/grasp_cell/sim_grasp_cell.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/geometry/pose.hpp"
#include "core/hw/trajectory.hpp"
#include "core/vision/projection.hpp"

namespace rfgrasp::sim {

using geometry::Pose;
using geometry::Vec3;

namespace {
// A body this much higher after the lift than before it rose with what was lifted.
constexpr double kCarriedRise_m = 0.03;
}  // namespace

double graspReward(bool held_something, bool held_target, const Vec3& p_target_W, const Vec3& g_W,
                   double rho_m) {
  if (held_target) return 1.0;
  if (!held_something) return 0.0;
  const double d = (p_target_W - g_W).norm();
  return d <= rho_m ? 1.0 : rho_m / d;
}

Expected<std::unique_ptr<SimGraspCell>> SimGraspCell::create(
    sim::Scene scene, std::shared_ptr<const robot::RobotModel> robot,
    const GraspCellOptions& options, std::uint64_t seed) {
  if (scene.targets.empty()) {
    return fail(ErrorCode::kInvalidArgument, "a training scene needs a target");
  }
  std::unique_ptr<SimGraspCell> cell(new SimGraspCell());
  cell->target_ = scene.targets.front();
  cell->scene_ = std::move(scene);
  cell->robot_ = std::move(robot);
  cell->options_ = options;
  cell->rng_.seed(seed);
  sim::RendererConfig rc;
  rc.num_threads = 1;
  auto r = sim::Renderer::create(rc);
  if (!r) return std::unexpected(r.error());
  cell->renderer_ = std::make_unique<sim::Renderer>(std::move(*r));
  auto w = sim::World::create(cell->scene_, *cell->robot_);
  if (!w) return std::unexpected(w.error());
  cell->world_ = std::move(*w);
  return cell;
}

SimGraspCell::~SimGraspCell() = default;

std::optional<Vec3> SimGraspCell::targetPosition() const {
  if (target_removed_) return std::nullopt;
  auto p = world_->objectPose(target_);
  if (!p) return std::nullopt;
  return p->translation();
}

Expected<vision::Heightmaps> SimGraspCell::observe(const Vec3& center_W,
                                                   const Vec3& camera_shift_W) {
  std::vector<sim::RenderPrimitive> prims;
  for (const sim::BodyState& b : world_->bodies()) {
    if (b.kind == sim::BodyKind::kArmLink || b.kind == sim::BodyKind::kFinger) continue;
    prims.push_back({b.shape, b.T_W_B, b.color, static_cast<std::int32_t>(prims.size())});
  }
  renderer_->setScene(prims);
  Pose T_W_C = Pose::Identity();
  geometry::Mat3 R;
  R.col(0) = -Vec3::UnitY();
  R.col(1) = -Vec3::UnitX();
  R.col(2) = -Vec3::UnitZ();
  T_W_C.linear() = R;
  T_W_C.translation() = Vec3(center_W.x() + camera_shift_W.x(), center_W.y() + camera_shift_W.y(),
                             options_.camera_height_m);
  hw::CameraIntrinsics K;  // D415 colour-aligned depth, 640 x 480
  sim::RenderOptions ro;
  ro.depth_noise = options_.render_noise;
  ro.lighting_variation = options_.render_noise;
  ro.color_noise_levels = options_.render_noise ? 2.0 : 0.0;
  hw::RgbdFrame frame = renderer_->render(T_W_C, K, ro, rng_);
  frame.T_W_C = T_W_C;
  const auto spec = vision::HeightmapSpec::square(center_W, options_.heightmap_px);
  return vision::buildHeightmaps(std::span(&frame, 1), spec);
}

Expected<bool> SimGraspCell::moveTo(const Pose& target) {
  const Pose start = robot_->tcpPose(world_->armState().q);
  hw::JointTrajectory traj;
  JointVector q = world_->armState().q;
  traj.points.push_back({q, 0.0});
  double t = 0.0;
  constexpr int kSteps = 8;
  for (int k = 1; k <= kSteps; ++k) {
    const Pose T = geometry::interpolatePose(start, target, static_cast<double>(k) / kSteps);
    auto next = robot_->inverseKinematicsNearest(T, q);
    if (!next) return false;
    t += hw::segmentDuration(q, *next, robot_->limits(), options_.speed_fraction, 0.05);
    traj.points.push_back({*next, t});
    q = *next;
  }
  auto r = world_->followTrajectory(traj, nullptr);
  if (!r) return false;
  return r->status == hw::ExecutionResult::Status::kCompleted;
}

Expected<bool> SimGraspCell::carryTo(const Vec3& p_W, double yaw_rad) {
  const JointVector q = world_->armState().q;
  const Pose now = robot_->tcpPose(q);
  const Vec3 from = now.translation();
  const double yaw_now = std::atan2(now.linear()(1, 0), now.linear()(0, 0));
  for (double z = std::max({options_.carry_height_m, p_W.z(), from.z()});
       z >= std::max(from.z(), p_W.z()) - 1e-9; z -= 0.05) {
    const Pose up = topDownPose(Vec3(from.x(), from.y(), z), yaw_now);
    const Pose over = topDownPose(Vec3(p_W.x(), p_W.y(), z), yaw_rad);
    if (!robot_->inverseKinematicsNearest(up, q) || !robot_->inverseKinematicsNearest(over, q)) {
      continue;
    }
    for (const Pose& T : {up, over, topDownPose(p_W, yaw_rad)}) {
      auto ok = moveTo(T);
      if (!ok || !*ok) return ok;
    }
    return true;
  }
  return moveTo(topDownPose(p_W, yaw_rad));  // nothing higher is reachable
}

Expected<GraspOutcome> SimGraspCell::execute(const plugin::GraspDecision& grasp) {
  GraspOutcome out;
  const auto p_target = targetPosition();
  // The yaw as decided, as the engine executes it (the policy turns it by pi where only the
  // other wrist turn keeps the camera clear).
  // A leaning grasp is approached along the tool's axis, leaning from above that line on.
  const double yaw = grasp.yaw_rad;
  const geometry::Lean lean{grasp.tilt_rad, grasp.pitch_rad};
  const Pose at = geometry::graspPose(grasp.p_W, yaw, lean);
  const Pose over = geometry::backAlongTool(at, options_.approach_height_m);
  bool ok = carryTo(over.translation(), yaw).value_or(false);
  if (ok && (lean.tilt_rad != 0.0 || lean.pitch_rad != 0.0)) ok = moveTo(over).value_or(false);
  if (ok) ok = moveTo(at).value_or(false);
  if (!ok) {
    out.faulted = true;
    out.note = world_->armFault().active() ? world_->armFault().message : "unreachable";
  } else {
    world_->closeGripper(options_.gripper_force_n, 0.1);
    const Vec3 lift(grasp.p_W.x(), grasp.p_W.y(),
                    std::max(options_.lift_height_m, grasp.p_W.z() + options_.approach_height_m));
    if (!moveTo(geometry::graspPose(lift, yaw, lean)).value_or(false)) {
      out.note = "lift stopped";
      out.lift_blocked = true;
    }
    out.held = world_->heldGroup();
  }
  out.target = out.held && *out.held == target_;
  out.reward =
      graspReward(out.held.has_value(), out.target, p_target.value_or(grasp.p_W), grasp.p_W);
  if (auto r = rebuild(out.held); !r) return std::unexpected(r.error());
  return out;
}

Expected<void> SimGraspCell::rebuild(const std::optional<std::string>& remove) {
  sim::Scene next = scene_;
  next.objects.clear();
  for (const sim::Object& o : scene_.objects) {
    if (remove && o.name == *remove) continue;
    sim::Object moved = o;
    if (auto p = world_->objectPose(o.name)) moved.T_W_O = *p;
    // What rose with the lifted thing (the contents of a box lifted by its rim, an item that
    // lay on the one grasped) goes where it goes, as the engine carries it away whole.
    if (remove && moved.T_W_O.translation().z() > o.T_W_O.translation().z() + kCarriedRise_m) {
      if (o.name == target_) target_removed_ = true;
      continue;
    }
    // Settled bodies sink a fraction of a millimetre into what they rest on; a new world wants
    // them above the table top.
    const double low = sim::worldBounds(moved.shape, moved.T_W_O).min.z();
    if (low < 0.0005) moved.T_W_O.translation().z() += 0.0005 - low;
    // Items pushed off the table are gone.
    const Vec3 c = moved.T_W_O.translation();
    if (c.z() < -0.02 || c.x() < next.table.x_min_m || c.x() > next.table.x_max_m ||
        c.y() < next.table.y_min_m || c.y() > next.table.y_max_m) {
      if (o.name == target_) target_removed_ = true;
      continue;
    }
    next.objects.push_back(moved);
  }
  if (remove && *remove == target_) target_removed_ = true;
  // A lifted box is set aside like an item (the engine's setAside); left in place, the policy
  // would lift it again and again.
  if (remove) {
    std::erase_if(next.occluders, [&](const sim::Occluder& o) { return o.name == *remove; });
  }
  next.covers.clear();
  if (target_removed_ || next.objects.empty()) {
    scene_ = std::move(next);
    return {};
  }
  auto w = sim::World::create(next, *robot_);
  if (!w) {
    // The disturbed pile cannot be rebuilt as a valid scene: this episode ends here.
    broken_ = true;
    scene_ = std::move(next);
    return {};
  }
  world_ = std::move(*w);
  scene_ = std::move(next);
  return {};
}

}  // namespace rfgrasp::sim
