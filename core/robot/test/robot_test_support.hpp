#pragma once
#include <string>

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

}  // namespace rfgrasp::robot::test
