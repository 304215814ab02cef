// A grasp's execution: over the top to above the grasp (upright), the lean there or higher up
// the tool's line where the turn would meet what was seen, the descent (contact: a failed
// attempt, backed out of), the close, and the lift in steps with an RF read cycle at each (for
// verify.cpp). What does not come up, or a lift out of reach, is let go of: a failed attempt,
// not the end of the task. A halt only for a fault or a cancel.
#include <fmt/format.h>

#include "core/engine/crossing.hpp"
#include "core/engine/run.hpp"
#include "core/geometry/top_down.hpp"

namespace rfgrasp::engine {

namespace {
// A lean over a grasp turns the tool about the tcp; where that turn would sweep the gripper or
// the camera through what was seen, it is made up to this many steps this far further up the
// tool's line, each checked at this many points of the turn with the links' spheres grown by
// the margin.
constexpr int kLeanRaises = 4;
constexpr double kLeanRaise_m = 0.04;
constexpr int kLeanChecks = 6;
constexpr double kLeanMargin_m = 0.01;

constexpr const char* kLiftResisted =
    "the lift met resistance: the fingers held or caught on something that does not come up "
    "(a wall or a rim)";
}  // namespace

// `lean`: GraspDecision::tilt_rad, pitch_rad. `reach`: how far what the fingers close on may
// span from them (vision::connectedReach).
Run::GraspResult Run::graspAt(const Vec3& p, double yaw, const geometry::Lean& lean, double reach) {
  const Leg leg(*this, &TravelBreakdown::grasping_m);
  GraspResult g;
  // A motion that did not get there: the end of the task where fatal, else a failed attempt.
  const auto notThere = [&](const char* motion, const Halt& h) {
    if (fatal(h)) {
      g.halt = during(motion, h);
    } else {
      g.note = during(motion, h).reason;
    }
    return g;
  };
  auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
  if (auto h = gripperHalt(opened)) {
    g.halt = *h;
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
      g.halt = noJointState(q.error());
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
  // Out of reach, or a contact backed out of: a failed attempt, not the end of the task.
  if (auto h = carryTo(lean_at.translation(), yaw)) {
    return notThere("the approach to the grasp", *h);
  }
  if (leaning) {
    if (auto h = moveLinear(lean_at, false, nullptr, 6)) {
      return notThere("the lean over the grasp", *h);
    }
  }
  bool contact = false;
  if (auto h = moveLinear(grasp, true, &contact)) {
    if (fatal(*h)) {
      g.halt = during("the descent to the grasp", *h);
    } else {
      g.note = "the descent is out of reach: " + h->reason;
    }
    return g;
  }
  if (contact) {
    // Back out along the way in, tolerating the contact that stopped the descent: the gripper
    // or the camera may still touch what it met, and a protective stop on the way out is
    // cleared like the one on the way in.
    g.note = fmt::format("the fingers hit something on the way down ({})", last_contact);
    if (auto h = moveLinear(over, true)) g.halt = during("the retreat from the grasp", *h);
    return g;
  }
  auto closed = e.dev_.gripper.close(e.config_.grip_force_n, e.config_.grip_speed_m_s);
  if (auto h = gripperHalt(closed)) {
    g.halt = *h;
    return g;
  }
  // Lift in steps, reading at each so that the tag's motion can be compared with the tcp's. A
  // stop on the way up means the fingers hold something that does not come (a bin's or a box's
  // wall) or caught on one: let go and back out, a failed attempt.
  const auto letGo = [&](std::string why) {
    g.note = std::move(why);
    auto released = e.dev_.gripper.open(e.config_.grip_speed_m_s);
    if (auto h = gripperHalt(released)) {
      g.halt = *h;
      return g;
    }
    if (auto h = moveLinear(over, true)) g.halt = during("the retreat from the grasp", *h);
    return g;
  };
  // Up to z: nothing when the tcp got there, else how the grasp ends.
  const auto liftTo = [&](double z, int steps) -> std::optional<GraspResult> {
    if (auto h = moveLinear(graspPose(Vec3(p.x(), p.y(), z), yaw, lean), true, &contact, steps)) {
      if (fatal(*h)) {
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
    if (!rfGuided()) continue;  // the colour baseline looks after the lift instead
    auto reads = read(e.config_.verification_cycle_s);
    if (!reads) {
      g.halt = faultHalt("RF reader without reads", reads.error());
      return g;
    }
    auto q = currentQ();
    if (!q) {
      g.halt = noJointState(q.error());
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
  if (auto h = gripperHalt(state)) {
    g.halt = *h;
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

}  // namespace rfgrasp::engine
