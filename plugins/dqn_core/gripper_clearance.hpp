#pragma once
// Which top-down grasps the gripper can reach without hitting what the heightmap shows: the two
// open fingers, the gripper body above them and the wrist camera beside it, at the tcp height the
// decision would use. Grasp candidates that would collide are dropped before the best Q is taken
// (the way grasp planners check candidates against the scene), so that a grasp never drives a
// finger into a neighbour or the gripper into a wall.

#include <cstdint>
#include <memory>
#include <vector>

#include "core/vision/heightmap.hpp"

namespace rfgrasp::dqn {

/// The 2F-85 on the UR5e wrist, as configs/robots/ur5e_cell.urdf models it (tcp at the
/// fingertips; heights above the tcp, widths along and across the closing direction).
struct GripperFootprint {
  double open_width_m = 0.085;        ///< between the open fingers' inner faces
  double finger_thickness_m = 0.010;  ///< along the closing direction
  double finger_width_m = 0.022;      ///< across it
  double body_above_tcp_m = 0.065;    ///< the gripper body's underside above the tcp
  double body_along_m = 0.075, body_across_m = 0.090;
  double body_height_m = 0.090;        ///< up to the flange (what is above: the arm's check)
  double camera_above_tcp_m = 0.1225;  ///< the D415's underside above the tcp
  double camera_offset_m = 0.080;      ///< its centre from the tcp along the closing direction
  double camera_along_m = 0.105, camera_across_m = 0.030;
  double camera_height_m = 0.025;
  /// Every footprint is grown by this on each side, two of the heightmap's 2 mm cells: the
  /// cells, the depth noise and the physics' contact margins leave no room for a finger that
  /// grazes a wall. Chosen on the grasp bench's training seeds (8000..8049, target success):
  /// 2 mm 0.88, 3 mm 0.88, 4 mm 0.90, 6 mm 0.82.
  double lateral_margin_m = 0.004;
  /// A leaning grasp is reached down the tool's leaned axis from this far back (the engine's
  /// approach height), so each part of a leaning gripper is checked over the whole of that line:
  /// the part as it stands at the grasp and everything it passes through above it along the
  /// axis. Straight down, what the parts pass through above the grasp stands higher than they
  /// do there, and the grasp's own check covers it.
  double lean_approach_m = 0.12;
};

/// Tcp height above the table of a grasp at a pixel: `depth_m` below the highest point of its
/// 3 x 3 neighbourhood, at least `min_z_m`.
double graspHeight(const vision::Heightmaps& crop, int row, int col, double depth_m,
                   double min_z_m);

/// Bits of clearGrasps' result: the grasp clears the heightmap with the wrist camera on the +u
/// side of the fingers (u: the closing direction, rotationAngle), which is the decision's yaw
/// graspYaw(rotation), or on the -u side, which is that yaw + pi.
inline constexpr std::uint8_t kClearCameraPlus = 1, kClearCameraMinus = 2;

/// The lean a result's camera bits hold for (bits 2..4: 0 straight down; 1 + 2 i + s the i-th of
/// clearGrasps' leans_rad, with s = 1 for its negative), in radians about u: positive tips the
/// tool's top toward the left of u (u turned +90 degrees about world z).
double leanOf(std::uint8_t bits, const std::vector<double>& leans_rad);
/// The kClear* bits of a result with the i-th lean (negative: the lean's opposite).
std::uint8_t withLean(std::uint8_t camera_bits, int lean_index, bool negative);

/// The pitch a result's camera bits hold for (bits 5..7, coded as leanOf's), in radians about
/// the axis across u: positive tips the tool's top toward +u, and so lowers the +u end of the
/// gripper and lifts its -u end. A result holds a lean or a pitch, never both.
double pitchOf(std::uint8_t bits, const std::vector<double>& leans_rad);
/// The kClear* bits of a result with the i-th pitch (negative: its opposite).
std::uint8_t withPitch(std::uint8_t camera_bits, int lean_index, bool negative);

/// GraspDecision::tilt_rad of a lean about u with the camera on the +u side (`camera_plus`) or
/// the -u side: the tcp's -x is the left of u in the first case, its right in the second.
inline double tiltOf(double lean_rad, bool camera_plus) {
  return camera_plus ? lean_rad : 0.0 - lean_rad;  // 0.0 - x: no -0 for no lean
}
/// GraspDecision::pitch_rad of a pitch across u (pitchOf), the camera on the +u side or the -u
/// side: the tcp's +y is -u in the first case, +u in the second.
inline double pitchRadOf(double pitch_rad, bool camera_plus) {
  return camera_plus ? 0.0 - pitch_rad : pitch_rad;
}

/// What rises this far above the fingertips between the open fingers is what they would close on.
inline constexpr double kGripRise_m = 0.005;

/// [16 rotations x rows x cols]: kClear* bits where the grasp at that pixel (only where `mask` is
/// set) and rotation clears the heightmap by `clearance_m`; 0 where it would collide either way,
/// and 0 where what lies between the open fingers (observed cells kGripRise_m above the tcp,
/// across the fingers' width) spans less than `min_grip_width_m` along the closing direction:
/// the fingers would close on air or on a feature thinner than any item, such as the rim of a
/// bin's wall.
///
/// Where nothing clears straight down, the gripper leaning about u by each of `leans_rad` in
/// the order given (the policy gives them smallest first), each both ways, is checked: the
/// fingers, the body and the camera as boxes turned about u at the tcp, each over the cells
/// under it no higher than its lowest point there. The first lean that clears is kept in the
/// result's bits (leanOf). A lean away from a wall beside the target lifts the body and the
/// camera over it, where straight down they hit it. Where no lean about u clears either, the
/// same angles are tried as pitches, about the axis across u (pitchOf): the camera reaches
/// 0.13 m out along u, and at the bottom of a bin its far end meets the wall ahead of it,
/// which a pitch lifts it over.
std::vector<std::uint8_t> clearGrasps(const vision::Heightmaps& crop,
                                      const std::vector<std::uint8_t>& mask, double depth_m,
                                      double min_z_m, double clearance_m,
                                      double min_grip_width_m = 0.0,
                                      const std::vector<double>& leans_rad = {},
                                      const GripperFootprint& gripper = {});

/// clearGrasps' leans asked for one grasp at a time, whether or not it clears straight down:
/// where the arm does not clear a grasp straight down, a lean puts the wrist and the forearm
/// elsewhere (arm_clearance.hpp). The crop must outlive it; each rotation's filtered images are
/// made when first asked for and kept.
class LeaningClearance {
 public:
  LeaningClearance(const vision::Heightmaps& crop, double depth_m, double min_z_m,
                   double clearance_m, const std::vector<double>& leans_rad,
                   const GripperFootprint& gripper = {});
  ~LeaningClearance();
  LeaningClearance(const LeaningClearance&) = delete;
  LeaningClearance& operator=(const LeaningClearance&) = delete;

  /// Every lean in which the grasp at (rotation, row, col) clears the crop, as clearGrasps'
  /// bits: the tilts in the order given, each both ways, then the pitches. Empty where none
  /// does (or without leans). What the fingers would close on is not checked here: it does not
  /// change with the lean (clearGrasps has checked it where it says the grasp clears).
  std::vector<std::uint8_t> leans(int rotation, int row, int col);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::dqn
