#include "core/engine/crossing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/geometry/pose.hpp"
#include "core/geometry/top_down.hpp"

namespace rfgrasp::engine {

using geometry::Pose;
using geometry::Vec3;

namespace {

// The joint state at `to` when the tcp follows a straight line there from `from` (joint state
// q) on one IK branch, the elbow bent to spec.elbow's side: checked every 2 cm and every
// spec.max_turn_step_rad of turn.
std::optional<JointVector> followLine(const robot::RobotModel& robot, const CrossingSpec& spec,
                                      const JointVector& q, const Pose& from, const Pose& to) {
  const double dist = (to.translation() - from.translation()).norm();
  const double turn = geometry::rotationDistance(from.linear(), to.linear());
  const int n = std::max({1, static_cast<int>(std::ceil(dist / 0.02)),
                          static_cast<int>(std::ceil(turn / spec.max_turn_step_rad))});
  JointVector prev = q;
  for (int k = 1; k <= n; ++k) {
    const Pose T = geometry::interpolatePose(from, to, static_cast<double>(k) / n);
    auto next = robot.inverseKinematicsNearest(T, prev, spec.elbow);
    if (!next || (*next - prev).head<5>().cwiseAbs().maxCoeff() > spec.max_joint_step_rad) {
      return std::nullopt;
    }
    prev = *next;
  }
  return prev;
}

// The height of what may stand in `area`: its seen cells' tallest, and an unseen cell as high
// as the rays that passed over it allow, up to the tallest thing seen (`tallest_seen`).
double heightWithUnseen(const mapping::ElevationMemory::Area& area, double tallest_seen) {
  const double seen_top = area.max_height_m;
  if (area.unseen == 0) return seen_top;
  return std::max(seen_top, std::min(tallest_seen, static_cast<double>(area.unseen_bound_m)));
}

}  // namespace

Crossing crossWay(const robot::RobotModel& robot, const mapping::ElevationMemory& memory,
                  const CrossingSpec& spec, const Vec3& from, double yaw_from, const Vec3& to,
                  double yaw_to, const JointVector& q) {
  Crossing out;
  const bool held = spec.hang_m > 0.0;
  const double tallest_seen = memory.maxHeight();
  const Eigen::Vector2d a = from.head<2>(), b = to.head<2>();
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spec.step_m)));
  const auto at = [&](int i) {
    const Eigen::Vector2d xy = a + (b - a) * (static_cast<double>(std::clamp(i, 0, n)) / n);
    return Vec3(xy.x(), xy.y(), 0.0);
  };
  const double dyaw = std::remainder(yaw_to - yaw_from, 2 * std::numbers::pi);
  const Vec3 base = robot.basePose().translation();
  JointVector seed = q;
  // The first line starts where the tool is, upright or not (after a view, the camera may look
  // askew); `from` not the tcp of q: upright there.
  Pose last = robot.tcpPose(q);
  if ((last.translation() - from).norm() > 1e-3) last = geometry::topDownPose(from, yaw_from);
  for (int i = 0; i <= n; ++i) {
    const double yaw = yaw_from + dyaw * (static_cast<double>(i) / n);
    const Vec3 xy = at(i);
    // A lean turns the tool's top toward the base: about the horizontal axis across the line
    // to it.
    Eigen::Vector2d out_dir = (xy - base).head<2>();
    out_dir = out_dir.norm() > 1e-6 ? out_dir.normalized() : Eigen::Vector2d::UnitX();
    const Vec3 lean_axis(-out_dir.y(), out_dir.x(), 0.0);
    std::optional<JointVector> ik;
    Pose pose;
    // Upright's, for the report where no lean reaches either.
    double short_under = 0.0, short_need = 0.0;
    bool short_unknown = false;
    for (const double tilt : spec.tilts_rad) {
      // Leaning by `tilt`, what is held swings out by hang * sin(tilt), and the lowest edge of
      // the gripper, or of what it holds, comes radius * sin(tilt) lower.
      const double s = std::sin(tilt);
      const auto area = memory.along(at(i - 1), at(i + 1), spec.radius_m + spec.hang_m * s);
      const double seen_top = area.max_height_m;
      const double any_top = heightWithUnseen(area, tallest_seen);
      const double dip = spec.radius_m * s;
      const double under = held ? any_top : seen_top;
      const double need = spec.table_height_m + under + spec.hang_m + spec.clearance_m + dip;
      if (tilt == spec.tilts_rad.front()) {
        short_under = under;
        short_need = need;
        short_unknown = held && area.unseen + area.marked > 0;
      }
      const double want = spec.table_height_m + any_top + (1.0 + spec.hang_tilt) * spec.hang_m +
                          spec.clearance_m + dip;
      // No lower than the way needs, and at the ends no lower than where the tcp is or is
      // going; with the fingers empty the ends need only that (the tcp goes straight up and
      // down there).
      double floor = need;
      if (i == 0) floor = held ? std::max(need, from.z()) : from.z();
      if (i == n) floor = held ? std::max(need, to.z()) : to.z();
      const double top = std::max({spec.carry_height_m, want, from.z(), to.z()});
      const Eigen::Matrix3d lean = Eigen::AngleAxisd(-tilt, lean_axis).toRotationMatrix();
      for (int k = 0;; ++k) {
        const double z = std::max(top - 0.02 * k, floor);
        pose = geometry::topDownPose(Vec3(xy.x(), xy.y(), z), yaw);
        pose.linear() = lean * pose.linear();
        ik = followLine(robot, spec, seed, last, pose);
        if (ik || z <= floor) break;
      }
      if (ik) break;
    }
    if (!ik) {
      out.short_at = xy;
      out.short_height_m = short_under;
      out.short_need_m = short_need;
      out.short_unknown = short_unknown;
      return out;
    }
    seed = *ik;
    last = pose;
    out.poses.push_back(last);
  }
  // Upright again on the way straight down to `to` (the carry's last move).
  if (!followLine(robot, spec, seed, last, geometry::topDownPose(to, yaw_to))) {
    out.poses.clear();
    out.short_at = Vec3(to.x(), to.y(), 0.0);
    out.short_height_m = memory.along(to, to, spec.radius_m).max_height_m;
    out.short_need_m = to.z();
    return out;
  }
  out.ok = true;
  return out;
}

bool turnClears(const robot::RobotModel& robot, const mapping::ElevationMemory& memory,
                double table_height_m, const Pose& leaned, double yaw, JointVector q,
                robot::RobotModel::ElbowSide elbow, int checks, double margin_m) {
  const Pose upright = geometry::topDownPose(leaned.translation(), yaw);
  for (int k = 0; k <= checks; ++k) {
    const Pose T = geometry::interpolatePose(upright, leaned, static_cast<double>(k) / checks);
    auto next = robot.inverseKinematicsNearest(T, q, elbow);
    if (!next) return false;
    q = *next;
    if (!armClears(robot, memory, table_height_m, q, margin_m, true)) return false;
  }
  return true;
}

bool armClears(const robot::RobotModel& robot, const mapping::ElevationMemory& memory,
               double table_height_m, const JointVector& q, double margin_m, bool count_unseen) {
  const double tallest = memory.maxHeight();
  for (const robot::PlacedSphere& sp : robot.placedSpheres(q)) {
    if (sp.link == "base_link" || sp.link == "shoulder_link") continue;
    const double r = sp.radius_m + margin_m;
    const auto area = memory.along(sp.center_W, sp.center_W, r);
    const double under = count_unseen ? heightWithUnseen(area, tallest) : area.max_height_m;
    if (table_height_m + under > sp.center_W.z() - r) return false;
  }
  return true;
}

bool looksAtWorkspace(const robot::RobotModel& robot, const JointVector& q,
                      const JointVector& home_q, const geometry::Aabb& workspace_W,
                      double table_height_m) {
  if ((q[2] < 0.0) != (home_q[2] < 0.0) || (q[4] < 0.0) != (home_q[4] < 0.0)) return false;
  const geometry::Pose T_W_C = robot.cameraPose(q);
  const Vec3 axis = T_W_C.linear().col(2);  // the optical axis
  if (axis.z() > -std::cos(geometry::kPi / 4)) return false;
  const Vec3 c = T_W_C.translation();
  const Vec3 at = c + axis * ((table_height_m - c.z()) / axis.z());
  return at.x() >= workspace_W.min.x() && at.x() <= workspace_W.max.x() &&
         at.y() >= workspace_W.min.y() && at.y() <= workspace_W.max.y();
}

}  // namespace rfgrasp::engine
