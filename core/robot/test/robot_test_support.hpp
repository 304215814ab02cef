#pragma once
#include <string>

#include "core/geometry/pose.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::robot::test {

inline std::string cellUrdfPath() {
  return std::string(RFGRASP_SOURCE_DIR) + "/configs/robots/ur5e_cell.urdf";
}

inline RobotModel loadCellModel() {
  auto model = RobotModel::loadFile(cellUrdfPath());
  RFGRASP_CHECK(model.has_value(), "the cell URDF must load in tests");
  return std::move(*model);
}

/// The cell's model, loaded once for the test binary.
inline const RobotModel& cellModel() {
  static const RobotModel model = loadCellModel();
  return model;
}

/// The cell's home joint state (configs/cells/sim-default.yaml's robot.home_q_rad).
inline JointVector cellHomeQ() {
  JointVector q;
  q << geometry::kPi, -1.2, 1.0, -1.37, -1.57, 0.0;
  return q;
}

}  // namespace rfgrasp::robot::test
