#pragma once
// The robot model check: what `make run` does until the daemon exists, and a quick way for an
// integrator to validate a new cell config and URDF.

#include <ostream>
#include <string>

#include "core/config/cell_config.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::tools {

struct RobotCheckReport {
  bool ok = true;
  int ik_solutions_at_home = 0;
  double ik_round_trip_error_m = 0.0;
  double lowest_sphere_above_table_m = 0.0;
  bool camera_sees_workspace = false;
};

/// Loads the robot of `cell`, applies base pose, hand-eye and acceleration limits.
Expected<robot::RobotModel> loadCellRobot(const config::CellConfig& cell);

/// Checks home pose FK/IK, table clearance and that the camera looks into the workspace;
/// writes a human-readable account to `out`.
RobotCheckReport checkRobot(const config::CellConfig& cell, const robot::RobotModel& model,
                            std::ostream& out);

}  // namespace rfgrasp::tools
