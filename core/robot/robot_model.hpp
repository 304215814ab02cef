#pragma once
// The cell's arm as a kinematic chain loaded from URDF (urdfdom): forward kinematics for any
// link, the geometric Jacobian, analytic inverse kinematics for the UR family, joint limits,
// collision spheres for clearance queries, and the wrist camera's pose.
//
// Frames: W world, B the arm's base link (T_W_B from the cell config), F the flange (tool0),
// E the tool centre point between the gripper's fingertips, C the camera's optical frame
// (z forward, x right, y down).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::robot {

/// Names of the frames the cell uses; defaults match configs/robots/ur5e_cell.urdf.
struct ChainSpec {
  std::string base_link = "base_link";
  std::string flange_link = "tool0";
  std::string tcp_link = "tcp";
  std::string camera_link = "camera_color_optical_frame";
};

/// A sphere fixed to a link, for conservative clearance queries.
struct CollisionSphere {
  std::string link;
  int chain_index = -1;  ///< 0 = base frame, k = frame after joint k (tool links: 6)
  /// Centre in the frame of the chain joint the link hangs from (chain_index), so that
  /// placing it needs one chain frame, not a per-link transform.
  geometry::Vec3 center_J = geometry::Vec3::Zero();
  double radius_m = 0.0;
};

/// A collision sphere placed in the world for a joint state.
/// One primitive collision shape of a link as the URDF gives it (collisionSpheres covers it
/// with spheres, which bulge past its faces).
struct CollisionShape {
  enum class Kind { kSphere, kBox, kCylinder };
  std::string link;
  Kind kind = Kind::kSphere;
  geometry::Pose T_L_S = geometry::Pose::Identity();  ///< in the link's frame; a cylinder along z
  /// A box's sides; a cylinder's radius, radius and length; a sphere's radius three times.
  geometry::Vec3 size_m = geometry::Vec3::Zero();
};

struct PlacedSphere {
  std::string link;
  geometry::Vec3 center_W = geometry::Vec3::Zero();
  double radius_m = 0.0;
};

/// The UR family's DH parameters (standard DH, alpha = {pi/2, 0, 0, pi/2, -pi/2, 0}).
struct UrDh {
  double d1 = 0.0, a2 = 0.0, a3 = 0.0, d4 = 0.0, d5 = 0.0, d6 = 0.0;
};

class RobotModel {
 public:
  /// Loads a URDF file. Errors name the file and what is wrong (malformed XML, a missing
  /// link or joint of the chain, a joint of an unsupported type, missing limits).
  static Expected<RobotModel> loadFile(const std::string& urdf_path, const ChainSpec& spec = {});
  /// Same, from URDF text; `source_name` is used in error messages.
  static Expected<RobotModel> loadString(const std::string& urdf_xml,
                                         const std::string& source_name,
                                         const ChainSpec& spec = {});

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  RobotModel(const RobotModel&);
  RobotModel& operator=(const RobotModel&);
  ~RobotModel();

  /// Pose of the arm's base in the world (identity unless set from the cell config).
  void setBasePose(const geometry::Pose& T_W_B);
  [[nodiscard]] const geometry::Pose& basePose() const;
  /// Replaces the URDF's flange-to-camera transform by a calibrated hand-eye transform.
  void setHandEye(const geometry::Pose& T_F_C);

  [[nodiscard]] const std::vector<std::string>& jointNames() const;
  [[nodiscard]] const JointLimits& limits() const;
  /// Overrides the acceleration limits (URDF has none).
  void setAccelerationLimits(const JointVector& acceleration_rad_s2);
  /// Empty when q is within limits, else a message naming the first joint outside.
  [[nodiscard]] Expected<void> checkLimits(const JointVector& q) const;

  /// World pose of any link of the model (chain links, the tcp, the camera, fixed children).
  [[nodiscard]] Expected<geometry::Pose> linkPose(const JointVector& q,
                                                  const std::string& link) const;
  [[nodiscard]] geometry::Pose flangePose(const JointVector& q) const;  ///< T_W_F
  [[nodiscard]] geometry::Pose tcpPose(const JointVector& q) const;     ///< T_W_E
  [[nodiscard]] geometry::Pose cameraPose(const JointVector& q) const;  ///< T_W_C
  [[nodiscard]] const geometry::Pose& flangeToTcp() const;              ///< T_F_E
  [[nodiscard]] const geometry::Pose& flangeToCamera() const;           ///< T_F_C

  /// Geometric Jacobian of the tcp in the world frame: rows 0-2 linear velocity of the tcp
  /// origin, rows 3-5 angular velocity, each column one joint.
  [[nodiscard]] Eigen::Matrix<double, 6, kArmDof> jacobian(const JointVector& q) const;
  /// Same for a point fixed to the flange (given in the flange frame).
  [[nodiscard]] Eigen::Matrix<double, 6, kArmDof> jacobianAt(const JointVector& q,
                                                             const geometry::Vec3& p_F) const;

  /// The UR DH parameters when the chain has the UR family's structure; empty otherwise.
  [[nodiscard]] const std::optional<UrDh>& urDh() const;

  /// All analytic IK solutions (up to 8) that put the tcp at T_W_E, each within joint limits
  /// (a 2*pi-equivalent is taken when it lies closer to zero within limits). kUnreachable when
  /// none exists, naming why (out of reach, wrist singular, outside joint limits).
  [[nodiscard]] Expected<std::vector<JointVector>> inverseKinematics(
      const geometry::Pose& T_W_E) const;
  /// The IK solution nearest to `seed` (each joint's 2*pi-equivalent chosen nearest the seed).
  /// The last joint counts a tenth as much as the others: turning the tool in place, even by a
  /// full turn where its limit asks for it, is preferred to taking the arm to another branch.
  [[nodiscard]] Expected<JointVector> inverseKinematicsNearest(const geometry::Pose& T_W_E,
                                                               const JointVector& seed) const;
  /// The way the elbow (q[2]) bends: the sign of its joint.
  enum class ElbowSide { kPositive, kNegative };
  /// Same among the solutions whose elbow bends to `elbow`'s side (full stretch, 0, counts as
  /// either): near full stretch the nearest solution can be the other side, and a motion that
  /// follows it turns the arm over. kUnreachable where no solution on that side exists.
  [[nodiscard]] Expected<JointVector> inverseKinematicsNearest(const geometry::Pose& T_W_E,
                                                               const JointVector& seed,
                                                               ElbowSide elbow) const;
  /// Same for a target pose of the flange rather than the tcp.
  [[nodiscard]] Expected<std::vector<JointVector>> inverseKinematicsFlange(
      const geometry::Pose& T_W_F) const;

  /// Collision spheres of every link with collision geometry, in their link frames.
  [[nodiscard]] const std::vector<CollisionSphere>& collisionSpheres() const;
  /// The primitive collision shapes the spheres cover, link by link.
  [[nodiscard]] const std::vector<CollisionShape>& collisionShapes() const;
  /// The spheres placed in the world for joint state q.
  [[nodiscard]] std::vector<PlacedSphere> placedSpheres(const JointVector& q) const;

 private:
  struct Impl;
  explicit RobotModel(std::unique_ptr<Impl> impl);
  Expected<JointVector> nearestSolution(const geometry::Pose& T_W_E, const JointVector& seed,
                                        std::optional<ElbowSide> elbow) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::robot
