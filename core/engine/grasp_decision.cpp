// The grasp decision: the camera straight above the target (the view the policies are trained
// on), heightmaps from the latest frames, the policy's answer, and, where its grasp lies far
// from that view, a look straight down on the grasp's site and a second answer. A refusal (no
// safe grasp from here) is the policy's answer, not a halt; a grasp that leans further than
// the engine executes is a halt.
#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "core/engine/crossing.hpp"
#include "core/engine/run.hpp"
#include "core/geometry/top_down.hpp"
#include "core/vision/color_match.hpp"

namespace rfgrasp::engine {

namespace {
// Grasp views after a refusal: the camera this far off the target (see moveToGraspView).
constexpr double kViewShift_m = 0.08;
// A grasp view's arm stands this far clear of what was seen (moveToGraspView).
constexpr double kViewMargin_m = 0.02;
}  // namespace

Run::Decision Run::decideGrasp(Search& s, plugin::GraspPolicy& policy) {
  Decision d;
  // The colour baseline decides its first grasp from where exploration stopped (the paper's
  // mechanical search), and takes a grasp view only after a refusal or an empty lift, where the
  // same view would give the same answer.
  const bool views = e.config_.grasp_view_height_m > 0.0 && (rfGuided() || s.view_turn > 0);
  // A view that cannot be had is no halt: the decision uses the current one.
  const auto view = [&](const Vec3& p, int turn, const char* motion) -> std::optional<Halt> {
    auto h = moveToGraspView(p, turn);
    if (!h) return std::nullopt;
    if (fatal(*h)) return during(motion, *h);
    event(events::GraspViewUnreachable{h->reason});
    return h;
  };
  if (views) {
    // The RF policy looks where the tag is; the colour baseline where it saw the colour
    // (no RF), and from where it stands when it saw none.
    const std::optional<Vec3> look_at =
        rfGuided() ? std::optional<Vec3>(s.est.p_W) : s.color_seen_W;
    if (look_at) {
      if (auto h = view(*look_at, s.view_turn, "the move to the grasp view"); h && fatal(*h)) {
        d.halt = h;
        return d;
      }
    }
  }
  // A frame from where the arm stands joins the decision's frames (the attempt returns there
  // after), and the heightmaps are built again from them all.
  const auto frameHere = [&]() -> std::optional<Halt> {
    JointVector q_now;
    auto frame = capture(q_now);
    if (!frame) return frame.error();
    s.last_view = e.robot_->tcpPose(q_now);
    s.frames.push_back(*std::move(frame));
    return std::nullopt;
  };
  const auto mapFrames = [&]() -> std::optional<Halt> {
    auto built = vision::buildHeightmaps(s.frames, vision::HeightmapSpec::tableWorkspace());
    if (!built) return failure("heightmaps: " + built.error().message);
    d.maps = *std::move(built);
    if (e.config_.target_color) {
      for (auto f = s.frames.rbegin(); f != s.frames.rend(); ++f) {
        if (auto c =
                vision::colorCentroid(*f, *e.config_.target_color, e.config_.target_color_match)) {
          s.color_seen_W = c;
          break;
        }
      }
    }
    return std::nullopt;
  };
  if ((d.halt = frameHere())) return d;
  if (views) {
    event(events::GraspView{s.frames.back().T_W_C.translation(), yawOf(*s.last_view)});
  }
  if ((d.halt = mapFrames())) return d;
  plugin::GraspRequest greq;
  greq.maps = &d.maps;
  greq.surroundings = &seen.map();
  greq.tag = belief(s.est);
  greq.target_color = e.config_.target_color;
  greq.gripper_max_width_m = e.dev_.gripper.maxWidth_m();
  greq.cancel = &cancel;
  greq.failed = s.failed_grasps;
  const auto decide = [&] {
    const auto start = std::chrono::steady_clock::now();
    auto made = policy.decide(greq);
    d.decide_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return made;
  };
  auto decision = decide();
  if (decision && views && e.config_.grasp_site_view_m > 0.0) {
    const Vec3 camera = s.frames.back().T_W_C.translation();
    const double off_m = (decision->p_W - camera).head<2>().norm();
    if (off_m > e.config_.grasp_site_view_m) {
      // Decided from cells seen at a slant: look at the grasp's site from above first.
      if (auto h = view(decision->p_W, 0, "the move to the grasp's site")) {
        if (fatal(*h)) {
          d.halt = h;
          return d;
        }
      } else {
        if ((d.halt = frameHere())) return d;
        event(events::GraspSiteView{s.frames.back().T_W_C.translation(), decision->p_W, off_m});
        if ((d.halt = mapFrames())) return d;
        decision = decide();
      }
    }
  }
  if (!decision && decision.error().code == ErrorCode::kUnreachable) {
    d.refusal = decision.error().message;
    return d;
  }
  if (!decision) {
    d.halt = failure("grasp policy: " + decision.error().message);
    return d;
  }
  const geometry::Lean lean{decision->tilt_rad, decision->pitch_rad};
  if (!std::isfinite(lean.tilt_rad) || !std::isfinite(lean.pitch_rad) ||
      geometry::leanAngle(lean) > plugin::kMaxGraspTilt_rad + 1e-9) {
    d.halt = failure(fmt::format(
        "grasp policy: its grasp leans {:.3f} rad from the vertical "
        "(tilt_rad {}, pitch_rad {}); the engine executes leans of at "
        "most {} rad",
        geometry::leanAngle(lean), lean.tilt_rad, lean.pitch_rad, plugin::kMaxGraspTilt_rad));
    return d;
  }
  d.grasp = *decision;
  return d;
}

// The camera straight above `p`, looking down, grasp_view_height_m above the table or lower
// where the arm cannot reach; the tcp beside it at the camera's offset. The first view puts the
// camera beyond the tcp as seen from the arm's base (the arm reaches no further over the scene
// than the camera looks). With `turn` > 0 (one per refusal or grasp that got nothing out) the
// tcp turns a quarter turn each about `p` and the camera moves kViewShift_m off `p` on its
// side, so that it sees down past another side of the walls around the target (further turns
// where that one is out of reach; the camera straight above the target again where no shifted
// view is). Nothing reachable: a halt without a fault.
std::optional<Halt> Run::moveToGraspView(const Vec3& p, int turn) {
  const Leg leg(*this, &TravelBreakdown::grasp_view_m);
  auto q = currentQ();
  if (!q) return noJointState(q.error());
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
    for (double h = e.config_.table_height_m + e.config_.grasp_view_height_m; h >= floor_m - 1e-9;
         h -= 0.05) {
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
        // Low views (far out, where the arm reaches no higher) can put the fingers on a bin's
        // rim: the arm there must stand clear of what was seen.
        auto q_view = ik(topDownPose(tcp, yaw), *q);
        if (!q_view ||
            !armClears(*e.robot_, seen, e.config_.table_height_m, *q_view, kViewMargin_m, false)) {
          continue;
        }
        const Pose now = e.robot_->tcpPose(*q);
        if (!crossWay(now.translation(), yawOf(now), tcp, yaw, *q).ok) continue;
        return carryTo(tcp, yaw);
      }
    }
    if (shift_m == 0.0) break;  // the straight view was the first and only one
  }
  return failure(
      fmt::format("no view straight above [{:.3f} {:.3f} {:.3f}] is within the arm's "
                  "reach over what stands around it; deciding from the current view",
                  p.x(), p.y(), p.z()));
}

}  // namespace rfgrasp::engine
