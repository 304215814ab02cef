#include "tools/rfgrasp-robot/robot_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

namespace rfgrasp::tools {

using geometry::Pose;
using geometry::Vec3;

Expected<robot::RobotModel> loadCellRobot(const config::CellConfig& cell) {
  robot::ChainSpec spec;
  spec.base_link = cell.robot.base_link;
  spec.flange_link = cell.robot.flange_link;
  spec.tcp_link = cell.robot.tcp_link;
  spec.camera_link = cell.robot.camera_link;
  auto model = robot::RobotModel::loadFile(cell.robot.urdf_path, spec);
  if (!model) return std::unexpected(model.error());
  model->setBasePose(cell.robot.T_W_B);
  model->setAccelerationLimits(cell.robot.acceleration_limits_rad_s2);
  if (cell.camera.T_F_C) model->setHandEye(*cell.camera.T_F_C);
  return model;
}

namespace {
std::string fmtPose(const Pose& T) {
  const Vec3 p = T.translation();
  const Vec3 rpy = geometry::rpyFromRotation(T.linear());
  return fmt::format("xyz [{:+.4f} {:+.4f} {:+.4f}] m  rpy [{:+.4f} {:+.4f} {:+.4f}] rad", p.x(),
                     p.y(), p.z(), rpy.x(), rpy.y(), rpy.z());
}
}  // namespace

RobotCheckReport checkRobot(const config::CellConfig& cell, const robot::RobotModel& model,
                            std::ostream& out) {
  RobotCheckReport report;
  auto check = [&](bool pass, const std::string& what) {
    out << (pass ? "  ok    " : "  FAIL  ") << what << "\n";
    report.ok = report.ok && pass;
  };
  const JointVector& q = cell.robot.home_q_rad;
  out << fmt::format("cell '{}' ({}), robot {}\n", cell.name, config::toString(cell.hardware),
                     cell.robot.urdf_path);
  for (int j = 0; j < kArmDof; ++j) {
    out << fmt::format("  joint {} {:<20} [{:+.3f}, {:+.3f}] rad  {:.3f} rad/s  {:.1f} rad/s2\n",
                       j + 1, model.jointNames()[j], model.limits().lower_rad[j],
                       model.limits().upper_rad[j], model.limits().velocity_rad_s[j],
                       model.limits().acceleration_rad_s2[j]);
  }
  out << "home q [rad]:";
  for (int j = 0; j < kArmDof; ++j) out << fmt::format(" {:+.4f}", q[j]);
  out << "\n";
  const Pose T_W_E = model.tcpPose(q);
  const Pose T_W_C = model.cameraPose(q);
  out << "  tcp    T_W_E " << fmtPose(T_W_E) << "\n";
  out << "  camera T_W_C " << fmtPose(T_W_C) << "\n";

  auto limits = model.checkLimits(q);
  check(limits.has_value(), limits ? "home pose within joint limits" : limits.error().message);
  check(model.urDh().has_value(), "chain has the UR family's DH structure (analytic IK)");

  auto sols = model.inverseKinematics(T_W_E);
  report.ik_solutions_at_home = sols ? static_cast<int>(sols->size()) : 0;
  auto nearest = model.inverseKinematicsNearest(T_W_E, q);
  if (nearest) {
    report.ik_round_trip_error_m =
        geometry::poseError(T_W_E, model.tcpPose(*nearest)).translation_m;
  }
  check(sols.has_value() && nearest.has_value() && (*nearest - q).norm() < 1e-9,
        fmt::format("IK at home: {} solutions, nearest to home recovers it (error {:.2e} m)",
                    report.ik_solutions_at_home, report.ik_round_trip_error_m));

  double lowest = std::numeric_limits<double>::infinity();
  std::string lowest_link;
  for (const auto& s : model.placedSpheres(q)) {
    const double clearance = s.center_W.z() - s.radius_m - cell.workspace.table_height_m;
    // The base and shoulder sit on the arm's own mount, not over the table.
    if (s.link == "base_link" || s.link == "shoulder_link") continue;
    if (clearance < lowest) {
      lowest = clearance;
      lowest_link = s.link;
    }
  }
  report.lowest_sphere_above_table_m = lowest;
  check(lowest > 0.0, fmt::format("{} collision spheres; lowest above the table: {} at {:.3f} m",
                                  model.collisionSpheres().size(), lowest_link, lowest));

  // The optical axis should meet the table inside the workspace bounds.
  const Vec3 o = T_W_C.translation();
  const Vec3 z = T_W_C.linear().col(2);
  if (z.z() < -1e-6) {
    const double t = (cell.workspace.table_height_m - o.z()) / z.z();
    const Vec3 hit = o + t * z;
    geometry::Aabb footprint = cell.workspace.bounds_W;
    footprint.min.z() = cell.workspace.table_height_m - 1e-6;
    footprint.max.z() = cell.workspace.table_height_m + 1e-6;
    report.camera_sees_workspace = footprint.contains(hit);
    check(report.camera_sees_workspace,
          fmt::format("camera's optical axis meets the table at [{:+.3f} {:+.3f}] m, {:.3f} m "
                      "away{}",
                      hit.x(), hit.y(), t,
                      report.camera_sees_workspace ? "" : " (outside the workspace)"));
  } else {
    check(false, "camera at home does not look down at the table");
  }
  out << (report.ok ? "robot model check passed\n" : "robot model check FAILED\n");
  return report;
}

}  // namespace rfgrasp::tools
