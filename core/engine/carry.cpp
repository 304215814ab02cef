// Carrying over the top: the tcp (and what the gripper holds) up, across a crossing that clears
// everything seen, and down; where part of the way was never seen, a look along it first; the
// way home and back to the grasp view the same way.
#include <fmt/format.h>

#include "core/engine/crossing.hpp"
#include "core/engine/run.hpp"
#include "core/geometry/top_down.hpp"

namespace rfgrasp::engine {

namespace {
// A carry across a way partly never seen looks along it at most this often (lookAlongTheWay).
constexpr int kWayLooks = 4;
}  // namespace

// Moves the tcp (pointing down, ending at `yaw`) to `p` over the top: straight up, across along
// a crossing (crossWay) and straight down to `p`, so that the gripper and what it holds clear
// the occluders and bins on the way (a joint-space move could sweep them through a wall). Where
// no way over is within the arm's reach, a halt without a fault, and the arm has not moved.
//
// Where part of the way was never seen, what is there counts as tall as the tallest thing seen
// (heightUnder), and where the gripper put something down, as tall as it may be; when that puts
// the crossing out of reach with something held, the arm first looks along the way
// (lookAlongTheWay), up to kWayLooks times, and plans again.
std::optional<Halt> Run::carryTo(const Vec3& p, double yaw) {
  for (int look = 0;; ++look) {
    auto q = currentQ();
    if (!q) return noJointState(q.error());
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
      return failure(fmt::format(
          "no way over what stands between the tcp and [{:.3f} {:.3f} {:.3f}] is within the "
          "arm's reach: at [{:.3f} {:.3f}] the cell rises to {:.2f} m, so the fingers must pass "
          "there at {:.2f} m",
          p.x(), p.y(), p.z(), way.short_at.x(), way.short_at.y(), way.short_height_m,
          way.short_need_m));
    }
    const auto corridor = seen.along(now.translation(), p, heldRadius());
    if (corridor.unseen + corridor.marked > 0 && look < kWayLooks) {
      auto looked = lookAlongTheWay(p);
      if (!looked) return looked.error();
      if (*looked) continue;
    }
    return failure(fmt::format(
        "cannot carry what the gripper holds to [{:.3f} {:.3f} {:.3f}]: it may hang {:.2f} m "
        "below the fingers and at [{:.3f} {:.3f}] the cell rises to {:.2f} m{}, so the tcp must "
        "cross there at {:.2f} m, out of the arm's reach",
        p.x(), p.y(), p.z(), held_hang_m, way.short_at.x(), way.short_at.y(), way.short_height_m,
        way.short_unknown ? " (as far as it is known)" : "", way.short_need_m));
  }
}

// The way over the top from the tcp at `from` to above `to` (crossing.hpp), for the gripper and
// what it holds now.
Crossing Run::crossWay(const Vec3& from, double yaw_from, const Vec3& to, double yaw_to,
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

// With something held and part of the way to `p` never seen (or only guessed, where the gripper
// put something down): rises as high as the arm reaches above where the tcp is and takes a
// frame; turns the camera toward `p` there and takes another, where what is held clears what
// stands around it; then goes as far toward `p` at that height as the seen way allows and takes
// a third. True when less of the way is unknown afterwards (plan again), false when nothing
// changed; a halt for a fault or a stop.
std::expected<bool, Halt> Run::lookAlongTheWay(const Vec3& p) {
  auto q = currentQ();
  if (!q) return std::unexpected(noJointState(q.error()));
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
  event(events::CarryLook{Vec3(from.x(), from.y(), *height), p, unknown_before});
  const Vec3 top(from.x(), from.y(), *height);
  const auto moveAndLook = [&](const Pose& T, int steps,
                               JointVector& q_now) -> std::optional<Halt> {
    if (auto h = moveLinear(T, false, nullptr, steps)) return h;
    if (auto frame = capture(q_now); !frame) return frame.error();
    return std::nullopt;
  };
  JointVector q_now;
  if (auto h = moveAndLook(topDownPose(top, yawOf(now)), 6, q_now)) return std::unexpected(*h);
  // Turning swings what is held around the tcp: only where it clears what stands there.
  double yaw = yawOf(now);
  if (heldCarryHeight(seen.along(from, from, radius), false) <= *height &&
      ik(topDownPose(top, facing), q_now)) {
    if (auto h = moveAndLook(topDownPose(top, facing), 8, q_now)) return std::unexpected(*h);
    yaw = facing;
  }
  // As far along the way as it is seen and clear at this height, and another look from there.
  for (double s = 1.0; s >= 0.1 - 1e-9; s -= 0.1) {
    const Vec3 stop = top + s * (Vec3(p.x(), p.y(), *height) - top);
    if ((stop - top).head<2>().norm() < 0.05) break;
    const auto way = seen.along(top, stop, radius);
    if (way.unseen + way.marked > 0 || heldCarryHeight(way, false) > *height) continue;
    if (!ik(topDownPose(stop, yaw), q_now)) continue;
    if (auto h = moveAndLook(topDownPose(stop, yaw), 12, q_now)) return std::unexpected(*h);
    break;
  }
  return unknown(e.robot_->tcpPose(q_now).translation()) < unknown_before;
}

// How far what the gripper holds may reach sideways from the fingers: the surface it was
// grasped on as the grasp's heightmaps showed it (an open box held by one wall spans its whole
// width from the fingers), kHeldRadiusMin_m with empty fingers.
double Run::heldRadius() const { return held_hang_m > 0.0 ? held_radius_m : kHeldRadiusMin_m; }

// The height above the table of what stands in `area`: the highest seen there, or, where some
// of it was never seen, the highest seen anywhere (what was not seen may be as tall), unless the
// rays that passed over those cells bound them lower.
double Run::heightUnder(const mapping::ElevationMemory::Area& area) const {
  double top = area.max_height_m;
  if (area.unseen > 0) {
    top = std::max(top, std::min(static_cast<double>(seen.maxHeight()),
                                 static_cast<double>(area.unseen_bound_m)));
  }
  return top;
}

// The tcp height at which what the gripper holds clears `area` (the way it is carried), with
// the margin for its tilt or without: 0 with empty fingers.
double Run::heldCarryHeight(const mapping::ElevationMemory::Area& area, bool tilt) const {
  if (held_hang_m <= 0.0) return 0.0;
  return e.config_.table_height_m + heightUnder(area) +
         (tilt ? 1.0 + kHangTilt : 1.0) * held_hang_m + kCarryClearance_m;
}

// After a grasp attempt, back over the top to where its decision's frame was taken (`view`),
// the next exploration's start: it looked at the target, and it lies nearer the next view than
// home does. Home where there is no such view or no way there.
std::optional<Halt> Run::backToView(const std::optional<Pose>& view) {
  const Leg leg(*this, &TravelBreakdown::grasp_view_m);
  if (view) {
    auto h = carryTo(view->translation(), yawOf(*view));
    if (!h) return std::nullopt;
    if (fatal(*h)) return during("the return to the grasp view", *h);
  }
  return goHome();
}

// Home over the top: the tcp up to the carry height and across to above home's position
// (carryTo), then the joint move into the home configuration. A joint-space move straight from
// a grasp pose among walls could sweep the arm through them.
std::optional<Halt> Run::goHome() {
  const Leg leg(*this, &TravelBreakdown::home_m);
  auto q = currentQ();
  if (!q) return noJointState(q.error());
  if ((e.config_.home_q - *q).cwiseAbs().maxCoeff() < 1e-6) return std::nullopt;
  const Pose home = e.robot_->tcpPose(e.config_.home_q);
  if (auto h = carryTo(home.translation(), yawOf(home))) {
    if (fatal(*h)) return during("the return home", *h);
    // No way over the top within reach from here: straight up as far as the arm reaches first,
    // where the joint move home sweeps above more of what stands around.
    q = currentQ();
    if (!q) return noJointState(q.error());
    const Pose now = e.robot_->tcpPose(*q);
    for (double z = std::max(e.config_.carry_height_m, now.translation().z());
         z > now.translation().z() + 0.02; z -= 0.02) {
      const Pose up =
          topDownPose(Vec3(now.translation().x(), now.translation().y(), z), yawOf(now));
      if (!ik(up, *q)) continue;
      if (auto hu = moveLinear(up, false, nullptr, 6); hu && fatal(*hu)) {
        return during("the return home", *hu);
      }
      break;
    }
  }
  if (auto h = moveJoints(e.config_.home_q)) return during("the return home", *h);
  return std::nullopt;
}

}  // namespace rfgrasp::engine
