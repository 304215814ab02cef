#pragma once
// Closed-form kinematics of the UR family (6R with three parallel middle axes and a spherical-
// like wrist offset), in standard DH form. Internal to core/robot; RobotModel is the API.

#include <array>
#include <optional>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::robot {

/// T_0_6 of the DH chain: prod_i Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
geometry::Pose urForward(const UrDh& dh, const JointVector& q);

/// DH parameters of a chain given as URDF joint origins and axes (joint k: origin[k] then a
/// rotation about axis[k]), when the chain reproduces the DH product; empty otherwise.
std::optional<UrDh> detectUrDh(const std::array<geometry::Pose, kArmDof>& origin,
                               const std::array<geometry::Vec3, kArmDof>& axis,
                               const geometry::Pose& T_6_F);

/// All distinct solutions (up to 8) for T_0_6, angles in (-pi, pi], each polished by Newton
/// steps to machine precision. `theta6_hint` is used for joint 6 at a wrist singularity
/// (sin q5 = 0), where only q4 + q6 is determined. kUnreachable when there is none.
Expected<std::vector<JointVector>> solveUrIk(const UrDh& dh, const geometry::Pose& T_0_6,
                                             double theta6_hint);

/// For each joint, the 2*pi-equivalent of q within limits nearest to seed; empty when some
/// joint has none.
std::optional<JointVector> representativeWithinLimits(const JointVector& q,
                                                      const JointLimits& limits,
                                                      const JointVector& seed);

}  // namespace rfgrasp::robot
