#pragma once
// How far the arm stays from what it cannot push away: the scene's fixed occluders and bins,
// against the links' URDF collision shapes (boxes, cylinders, spheres), which is what the
// simulated arm stops at (world.hpp). Exact distances between convex shapes: Bullet's GJK, with
// EPA where two overlap. The scene generator asks it whether a target can be grasped at all.

#include <memory>
#include <string>
#include <vector>

#include "core/robot/robot_model.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

class FixedClearance {
 public:
  /// The fixed bodies as the scene has them now (its occluders with `fixed` and its place bins).
  /// `robot` must outlive this.
  FixedClearance(const Scene& scene, const robot::RobotModel& robot);
  ~FixedClearance();
  FixedClearance(const FixedClearance&) = delete;
  FixedClearance& operator=(const FixedClearance&) = delete;

  /// The least distance at joint state q between a link and a fixed body, negative where they
  /// overlap (by that much); `beyond_m` where none comes within `beyond_m`.
  [[nodiscard]] double distance(const JointVector& q, double beyond_m = 0.05) const;
  /// The link and the body of the least distance found by the last call (empty when none).
  [[nodiscard]] const std::string& nearestLink() const;
  [[nodiscard]] const std::string& nearestBody() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::sim
