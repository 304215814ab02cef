#pragma once
// Inside sim/world only (it includes Bullet, built in double precision here): the conversions
// between Eigen and Bullet, and the Bullet shapes of the scene's primitives and of the arm's
// URDF collision shapes, which the world and FixedClearance both build.

#include <btBulletCollisionCommon.h>

#include <Eigen/Geometry>
#include <memory>
#include <variant>

#include "core/robot/robot_model.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim::bullet {

/// Bullet's default 4 cm margin would swallow 3 cm objects and round a 6 mm wall away.
inline constexpr double kShapeMargin_m = 0.0005;

inline btVector3 toBt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

inline btTransform toBt(const Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), toBt(T.translation()));
}

/// The primitive as a convex Bullet shape, centred on its frame (a cylinder and a capsule
/// along z), with the small margin where Bullet keeps one inside the shape.
inline std::unique_ptr<btConvexShape> makeShape(const Shape& shape) {
  std::unique_ptr<btConvexShape> s;
  if (const auto* b = std::get_if<Box>(&shape)) {
    s = std::make_unique<btBoxShape>(toBt(0.5 * b->size_m));
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    s = std::make_unique<btCylinderShapeZ>(btVector3(c->radius_m, c->radius_m, 0.5 * c->height_m));
  } else if (const auto* sp = std::get_if<Sphere>(&shape)) {
    s = std::make_unique<btSphereShape>(sp->radius_m);
  } else {
    const auto& cap = std::get<Capsule>(shape);
    s = std::make_unique<btCapsuleShapeZ>(cap.radius_m, cap.length_m);
  }
  if (!std::holds_alternative<Sphere>(shape)) s->setMargin(kShapeMargin_m);
  return s;
}

/// An arm link's URDF collision shape as a scene primitive, in its own frame (T_L_S places it).
inline Shape armShape(const robot::CollisionShape& s) {
  switch (s.kind) {
    case robot::CollisionShape::Kind::kBox:
      return Box{s.size_m};
    case robot::CollisionShape::Kind::kCylinder:
      return Cylinder{s.size_m.x(), s.size_m.z()};
    case robot::CollisionShape::Kind::kSphere:
      break;
  }
  return Sphere{s.size_m.x()};
}

}  // namespace rfgrasp::sim::bullet
