// Letting go of what the gripper holds: into a bin (over the top), at a place position, aside
// away from the target where the camera saw room, or back where it was lifted from.
#include <fmt/format.h>

#include <algorithm>

#include "core/engine/crossing.hpp"
#include "core/engine/run.hpp"
#include "core/geometry/top_down.hpp"

namespace rfgrasp::engine {

namespace {
// Putting down: what the gripper holds is let go this far above what is under it.
constexpr double kDropClearance_m = 0.03;
// A carry that met something with an item held plans again with the item hanging this much
// lower, at most this often (dropAt).
constexpr double kContactHang_m = 0.05;
constexpr int kContactReplans = 2;
// Setting aside: no nearer the target than this, so as not to bury it again ...
constexpr double kSetAsideAway_m = 0.25;
// ... and where nothing seen rises above kFreeHeight_m within what is held plus this margin.
constexpr double kSetAsideMargin_m = 0.02;
constexpr double kFreeHeight_m = 0.02;
}  // namespace

// Lowers what the gripper holds straight back to where the grasp at `p` (leaning by `lean`)
// lifted it, lets go and rises again; where a carry stopped on the way left it elsewhere, it is
// first carried back over the spot (as far as that goes). Contact on the way down ends the
// descent there: what it rested on may have settled.
std::optional<Halt> Run::putBack(const Vec3& p, double yaw, const geometry::Lean& lean) {
  const Leg leg(*this, &TravelBreakdown::set_aside_m);
  auto q = currentQ();
  if (!q) return noJointState(q.error());
  if ((e.robot_->tcpPose(*q).translation() - p).head<2>().norm() > 0.01) {
    if (auto h = carryTo(p + Vec3(0, 0, e.config_.approach_height_m), yaw); h && fatal(*h)) {
      return during("putting the item back", *h);
    }
  }
  bool contact = false;
  const Vec3 rest = p + Vec3(0, 0, kDropClearance_m);
  if (auto h = moveLinear(graspPose(rest, yaw, lean), true, &contact)) {
    return during("putting the item back", *h);
  }
  auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
  if (auto h = gripperHalt(opened)) return *h;
  held_hang_m = 0.0;
  if (auto h = moveLinear(
          geometry::backAlongTool(graspPose(p, yaw, lean), e.config_.approach_height_m), true)) {
    return during("the retreat from putting the item back", *h);
  }
  return std::nullopt;
}

// Carries what the gripper holds to above `p` and lets go, no lower than where it clears what
// was seen below (it may hang held_hang_m under the fingers). The memory then counts the spot
// as occupied as high as what was let go may stand, and a frame from there corrects that where
// the camera sees it. With `unseen_as_tallest`, what was never seen there counts as tall as the
// tallest thing seen (heightUnder): a spot chosen with parts of it unseen.
//
// What the gripper holds meeting something on the way (a contact backed out of) hangs lower or
// reaches further than it seemed: the carry is planned again with kContactHang_m more hang, up
// to kContactReplans times.
std::optional<Halt> Run::dropAt(const Vec3& p, bool unseen_as_tallest) {
  const double radius = heldRadius();
  const double under = underDrop(p, unseen_as_tallest);
  for (int replan = 0;; ++replan) {
    auto h = carryTo(releasePoint(p, under));
    if (!h) break;
    if (!h->contact || replan >= kContactReplans) return during("carrying the item", *h);
    held_hang_m += kContactHang_m;
  }
  auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
  if (auto h = gripperHalt(opened)) return *h;
  seen.markOccupied(p, radius, static_cast<float>(under + std::max(held_hang_m, 0.05)));
  held_hang_m = 0.0;
  // A look from where it was let go replaces the guess with what the camera sees of it.
  JointVector q_now;
  if (auto frame = capture(q_now); !frame) return frame.error();
  return std::nullopt;
}

// What stands under a drop at `p`, for what is held now (dropAt).
double Run::underDrop(const Vec3& p, bool unseen_as_tallest) const {
  const auto area = seen.along(p, p, heldRadius());
  return unseen_as_tallest ? heightUnder(area) : area.max_height_m;
}

// Where what is held is let go over `p`: no lower than p, and clear of `under` by what hangs
// from the fingers (tilted) and kDropClearance_m.
Vec3 Run::releasePoint(const Vec3& p, double under) const {
  return Vec3(p.x(), p.y(),
              std::max(p.z(), e.config_.table_height_m + under + (1.0 + kHangTilt) * held_hang_m +
                                  kDropClearance_m));
}

// Puts what the gripper holds down away from the target (at least kSetAsideAway_m from it), on
// a spot of the workspace where the camera saw nothing standing within reach of what is held:
// the one nearest the tcp (set_aside_nearest: the shortest carry) or else the configured place
// first and then the spot nearest it. The configured place counts as seen (the cell's layout
// keeps it clear); where no spot was seen whole, the nearest whose seen part is clear. Spots
// with no way over within the arm's reach (crossWay, as the carry will go) are passed over.
std::optional<Halt> Run::setAside(const Vec3& target_W) {
  const Leg leg(*this, &TravelBreakdown::set_aside_m);
  const double lift = e.config_.approach_height_m + 0.05;
  const Vec3 preferred = e.config_.set_aside_p_W;
  auto q = currentQ();
  if (!q) return noJointState(q.error());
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
      const mapping::ElevationMemory::Area area = seen.along(spot, spot, footprint);
      if (area.max_height_m > kFreeHeight_m) continue;
      // The configured place needs no look (the cell's layout keeps it clear); another spot
      // does, up to the shadows of a few cells.
      if (whole_seen && spot != preferred && area.unseen > area.cells / 10) continue;
      const Vec3 drop = spot + Vec3(0, 0, lift);
      const Vec3 release = releasePoint(drop, underDrop(drop, !whole_seen));
      if (!ik(topDownPose(release, 0.0), *q) || !crossWay(from, yawOf(now), release, 0.0, *q).ok) {
        continue;
      }
      return setDown(drop, !whole_seen);
    }
  }
  return setDown(preferred + Vec3(0, 0, lift));  // nothing better seen: the configured place
}

// dropAt for setAside, and a set_aside event where it let go (an operator finds it there).
std::optional<Halt> Run::setDown(const Vec3& p, bool unseen_as_tallest) {
  auto h = dropAt(p, unseen_as_tallest);
  if (!h) event(events::SetAside{Vec3(p.x(), p.y(), e.config_.table_height_m)});
  return h;
}

// Whether a disc of `radius` about `spot` may reach one of the cell's bins (each up to
// kBinRadius_m about its drop point), seen or not.
bool Run::nearBin(const Vec3& spot, double radius) const {
  for (const auto& [name, drop] : e.config_.bins) {
    if ((spot - drop).head<2>().norm() < radius + kBinRadius_m) return true;
  }
  return false;
}

// The bin a task names, or the cell's default where it names none.
const std::string& Run::binNameOf(const std::string& bin_name) const {
  return bin_name.empty() ? e.config_.default_bin : bin_name;
}

// Where a tag dropped into a bin is found (the bin is checked to exist before the task).
PlaceGoal Run::binGoalOf(const std::string& bin_name) const {
  const std::string& name = binNameOf(bin_name);
  const auto it = e.config_.bins.find(name);
  return binGoal(name, it == e.config_.bins.end() ? Vec3::Zero() : it->second, kBinRadius_m);
}

// A halt where the cell has no such bin (nor a default one where none is named).
std::optional<Halt> Run::noBin(const std::string& bin_name) const {
  const std::string& name = binNameOf(bin_name);
  if (e.config_.bins.contains(name)) return std::nullopt;
  return failure(name.empty() ? "no bin given and the cell has no default bin"
                              : fmt::format("no bin '{}' in this cell", name));
}

std::optional<Halt> Run::placeInBin(const std::string& bin_name) {
  const Leg leg(*this, &TravelBreakdown::placing_m);
  if (auto h = noBin(bin_name)) return h;
  return dropAt(e.config_.bins.at(binNameOf(bin_name)));
}

std::optional<Halt> Run::placeAt(const Vec3& p) {
  const Leg leg(*this, &TravelBreakdown::placing_m);
  if (auto h = moveTo(topDownPose(p + Vec3(0, 0, e.config_.approach_height_m), 0.0))) return h;
  if (auto h = moveLinear(topDownPose(p, 0.0))) return h;
  auto opened = e.dev_.gripper.open(e.config_.grip_speed_m_s);
  if (auto h = gripperHalt(opened)) return *h;
  held_hang_m = 0.0;
  return moveLinear(topDownPose(p + Vec3(0, 0, e.config_.approach_height_m), 0.0));
}

}  // namespace rfgrasp::engine
