// RF verification of a lift (paper §V-C): which wanted tag rose with the gripper, between the
// fingers (held) or in or under what they hold (along, the box a target lies in), and what
// becomes of what rose: a wanted item is placed and located where it was put; what holds a
// wanted tag elsewhere goes back where it was; anything else is set aside.
#include "core/engine/run.hpp"
#include "core/rf/epc.hpp"
#include "core/vision/color_match.hpp"

namespace rfgrasp::engine {

namespace {
// A tag that rose with what is held may lie this far below the table under the grasp, for the
// held fit's spread (heldVolume_E).
constexpr double kHeldVolumeBelow_m = 0.03;
// Fingers closed narrower than this hold no item (the thinnest the cell handles is 3 cm across)
// but a wall or a rim: the wall of a box the target may lie in, whose tag then rises with it.
constexpr double kThinnestItem_m = 0.015;
}  // namespace

// Where in the tcp frame (z down, along the fingers) a tag may be that rose with what the
// gripper holds: as far sideways as that reaches and down to the table under the grasp.
geometry::Aabb Run::heldVolume_E() const {
  const geometry::Aabb& fingers = e.config_.verification.hold_volume_E;
  const double r = std::max(heldRadius(), fingers.max.x());
  return {{-r, -r, fingers.min.z()},
          {r, r, std::max(fingers.max.z(), held_hang_m + kHeldVolumeBelow_m)}};
}

// A tag that rose with the gripper further from the fingers than a held item's can be: in or
// under what the fingers closed on (the box it lies in). So is one that rose as a held item's
// would, when the fingers hold a wall (narrower than any item): the box's wall beside the
// target in it.
Run::Rose Run::whatRose(const Search& s, const GraspResult& result) const {
  Rose rose;
  const bool wall_held = result.grip_width_m < kThinnestItem_m;
  std::vector<hw::Epc> candidates{s.target};
  for (const auto& a : s.also) {
    if (!s.placed_epcs.contains(rf::toHex(a))) candidates.push_back(a);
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
      rose.held = c;
      break;
    }
    if (!rose.along && v && v->in_hand) {
      rose.along = c;
    } else if (!rose.along) {
      rf::GraspVerificationConfig wide = e.config_.verification;
      wide.hold_volume_E = heldVolume_E();
      if (auto w = e.localizer_.verifyHeld(cycles, wide); w && w->in_hand) rose.along = c;
    }
  }
  return rose;
}

Run::AfterLift Run::dealWithLift(Search& s, const GraspResult& result,
                                 const plugin::GraspDecision& decision, const Vec3& p,
                                 const geometry::Lean& lean) {
  AfterLift after;
  const int attempt = s.out.attempts;
  const double yaw = decision.yaw_rad;
  ++report.grasps_lifted;
  // Something rose: the scene changed, and what lifted nothing may lift something now; what
  // proved immovable (a fixed bin's rim) stays so, and its record is kept.
  std::erase_if(s.failed_grasps, [](const plugin::TriedGrasp& t) { return !t.immovable; });
  enter(Phase::kVerifying);
  const Rose rose = whatRose(s, result);
  if (rose.held) {
    const hw::Epc& held = *rose.held;
    ++report.grasp_successes;
    if (held == s.target) {
      target_grasped = true;
      report.traveled_until_grasp_m = report.traveled_m;
    }
    event(events::GraspSuccess{rf::toHex(held), attempt});
    enter(Phase::kPlacing);
    if ((after.halt = s.place(held))) return after;
    // The tag is located where it was put (the paper's sort ends once every target is located
    // in the bin): what came up may have been the box the tag lay in, and a tag can fall out of
    // it, or off the rim, on the way. Where the reader does not hear it now (a metal bin), the
    // drop stands.
    auto there = localize(held);
    if (there) located(held, *there);
    if (there && !atGoal(there->estimate, s.goal, kPlaceSigmas)) {
      event(events::PlaceMissed{rf::toHex(held), attempt, there->estimate.p_W, s.goal.name});
      if (held == s.target) {
        target_grasped = false;
        s.est = there->estimate;
      }
      // The scene changed where it fell: map afresh, and search again from here.
      s.failed_grasps.clear();
      s.map->reset();
      after.again = true;
      return after;
    }
    s.placed_epcs.insert(rf::toHex(held));
    if (held == s.target) {
      s.out.placed = true;
      after.done = true;
    }
    // Another item of the sort: placed too; the target is still to be found.
    return after;
  }
  if (rose.along) {
    // What came up carries a tag the task wants, though not between the fingers (the box it
    // lies in): set aside, it would take the tag with it and may lose it on the way. It goes
    // back where it was, and no grasp is tried on it again (immovable).
    event(events::LiftedWithOther{rf::toHex(*rose.along), attempt});
    enter(Phase::kPlacing);
    if ((after.halt = putBack(p, yaw, lean))) return after;
    s.gotNothing({decision.p_W, yaw, true});
    return after;
  }
  // Something else came up: put it aside, never into the target bin.
  event(events::GraspedOther{attempt});
  enter(Phase::kPlacing);
  after.halt = setAsideOrPutBack(s, s.est.p_W, decision, p, lean);
  return after;
}

std::optional<Halt> Run::setAsideOrPutBack(Search& s, const Vec3& target_W,
                                           const plugin::GraspDecision& decision, const Vec3& p,
                                           const geometry::Lean& lean) {
  auto h = setAside(target_W);
  if (!h) return std::nullopt;
  if (fatal(*h)) return h;
  // Nowhere it can be carried: back where it was lifted from, and another grasp.
  event(events::SetAsideFailed{s.out.attempts, h->reason});
  if (auto back = putBack(p, decision.yaw_rad, lean)) return back;
  s.gotNothing({decision.p_W, decision.yaw_rad});
  return std::nullopt;
}

// A frame from the lift's height: the pixels of the target's colour in the held volume (what
// hangs between and under the fingers, no lower than the table under the grasp was).
std::expected<int, Halt> Run::colorInHand() {
  JointVector q;
  auto frame = capture(q);
  if (!frame) return std::unexpected(frame.error());
  const Pose tcp = e.robot_->tcpPose(q);
  geometry::Aabb box = heldVolume_E();
  // As wide as what is held reaches, not the whole box a rim grasp may lift.
  const double r = std::min(held_radius_m, kHeldRadiusMin_m + kHeldRadiusMargin_m);
  box.min.head<2>() = -Eigen::Vector2d::Constant(r);
  box.max.head<2>() = Eigen::Vector2d::Constant(r);
  box.max.z() = std::min(box.max.z(), held_hang_m);
  return vision::countColorPixelsIn(*frame, *e.config_.target_color,
                                    topDownPose(tcp.translation(), yawOf(tcp)), box,
                                    e.config_.target_color_match);
}

Run::AfterLift Run::dealWithLiftByColor(Search& s, const plugin::GraspDecision& decision,
                                        const Vec3& p, const geometry::Lean& lean) {
  AfterLift after;
  const int attempt = s.out.attempts;
  ++report.grasps_lifted;
  std::erase_if(s.failed_grasps, [](const plugin::TriedGrasp& t) { return !t.immovable; });
  enter(Phase::kVerifying);
  auto pixels = colorInHand();
  if (!pixels) {
    after.halt = pixels.error();
    return after;
  }
  if (*pixels >= e.config_.color_held_pixels) {
    // Taken for the target: into the bin, and the task is done (nothing checks the drop).
    ++report.grasp_successes;
    target_grasped = true;
    report.traveled_until_grasp_m = report.traveled_m;
    event(events::GraspSuccess{rf::toHex(s.target), attempt});
    enter(Phase::kPlacing);
    if ((after.halt = s.place(s.target))) return after;
    s.placed_epcs.insert(rf::toHex(s.target));
    s.out.placed = true;
    after.done = true;
    return after;
  }
  event(events::GraspedOther{attempt});
  enter(Phase::kPlacing);
  // Away from where the colour was seen, or from the grasp where it never was.
  after.halt = setAsideOrPutBack(s, s.color_seen_W.value_or(decision.p_W), decision, p, lean);
  return after;
}

}  // namespace rfgrasp::engine
