#pragma once
// Which top-down grasps the gripper can reach without hitting what the heightmap shows: the two
// open fingers, the gripper body above them and the wrist camera beside it, at the tcp height the
// decision would use. Grasp candidates that would collide are dropped before the best Q is taken
// (the way grasp planners check candidates against the scene), so that a grasp never drives a
// finger into a neighbour or the gripper into a wall.

#include <cstdint>
#include <vector>

#include "core/vision/heightmap.hpp"

namespace rfgrasp::dqn {

/// The 2F-85 on the UR5e wrist, as configs/robots/ur5e_cell.urdf models it (tcp at the
/// fingertips; heights above the tcp, widths along and across the closing direction).
struct GripperFootprint {
  double open_width_m = 0.085;         ///< between the open fingers' inner faces
  double finger_thickness_m = 0.010;   ///< along the closing direction
  double finger_width_m = 0.022;       ///< across it
  double body_above_tcp_m = 0.065;     ///< the gripper body's underside above the tcp
  double body_along_m = 0.075, body_across_m = 0.090;
  double camera_above_tcp_m = 0.1225;  ///< the D415's underside above the tcp
  double camera_offset_m = 0.080;      ///< its centre from the tcp along the closing direction
  double camera_along_m = 0.105, camera_across_m = 0.030;
  /// Every footprint is grown by this on each side, two of the heightmap's 2 mm cells: the
  /// cells, the depth noise and the physics' contact margins leave no room for a finger that
  /// grazes a wall. Chosen on the grasp bench's training seeds (8000..8049, target success):
  /// 2 mm 0.88, 3 mm 0.88, 4 mm 0.90, 6 mm 0.82.
  double lateral_margin_m = 0.004;
};

/// Tcp height above the table of a grasp at a pixel: `depth_m` below the highest point of its
/// 3 x 3 neighbourhood, at least `min_z_m`.
double graspHeight(const vision::Heightmaps& crop, int row, int col, double depth_m,
                   double min_z_m);

/// Bits of clearGrasps' result: the grasp clears the heightmap with the wrist camera on the +u
/// side of the fingers (u: the closing direction, rotationAngle), which is the decision's yaw
/// graspYaw(rotation), or on the -u side, which is that yaw + pi.
inline constexpr std::uint8_t kClearCameraPlus = 1, kClearCameraMinus = 2;

/// What rises this far above the fingertips between the open fingers is what they would close on.
inline constexpr double kGripRise_m = 0.005;

/// [16 rotations x rows x cols]: kClear* bits where the grasp at that pixel (only where `mask` is
/// set) and rotation clears the heightmap by `clearance_m`; 0 where it would collide either way,
/// and 0 where what lies between the open fingers (observed cells kGripRise_m above the tcp,
/// across the fingers' width) spans less than `min_grip_width_m` along the closing direction:
/// the fingers
/// would close on air or on a feature thinner than any item, such as the rim of a bin's wall.
std::vector<std::uint8_t> clearGrasps(const vision::Heightmaps& crop,
                                      const std::vector<std::uint8_t>& mask, double depth_m,
                                      double min_z_m, double clearance_m,
                                      double min_grip_width_m = 0.0,
                                      const GripperFootprint& gripper = {});

}  // namespace rfgrasp::dqn
