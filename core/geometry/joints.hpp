#pragma once
// Joint-space quantities of the cell's 6-DOF arm.

#include <Eigen/Core>

namespace rfgrasp {

constexpr int kArmDof = 6;

/// Joint positions q (rad), velocities (rad/s) or increments u, one entry per arm joint.
using JointVector = Eigen::Matrix<double, kArmDof, 1>;

/// Per-joint limits, as a URDF and the cell config give them.
struct JointLimits {
  JointVector lower_rad = JointVector::Constant(-6.283185307179586);
  JointVector upper_rad = JointVector::Constant(6.283185307179586);
  JointVector velocity_rad_s = JointVector::Constant(3.141592653589793);
  JointVector acceleration_rad_s2 = JointVector::Constant(8.0);
};

}  // namespace rfgrasp
