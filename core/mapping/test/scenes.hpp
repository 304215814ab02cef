#pragma once
// Scenes shared by the mapping tests: one box occluder on the table, seen from the front and
// then from the side.

#include "core/mapping/testing/synthetic_scene.hpp"
#include "core/mapping/world_map.hpp"

namespace rfgrasp::mapping::test {

inline testing::SyntheticScene boxScene() {
  testing::SyntheticScene scene;
  scene.boxes.push_back(geometry::Aabb{{0.553, -0.152, 0.0}, {0.653, 0.148, 0.253}});
  return scene;
}

inline const geometry::Vec3 kFrontEye{0.20, 0.0, 0.50};
inline const geometry::Vec3 kSideEye{0.72, -0.55, 0.45};
/// Behind the box from kFrontEye, on the table: hidden from the front, seen from the side.
inline const geometry::Vec3 kTag{0.72, 0.0, 0.03};

inline geometry::Pose frontPose() { return testing::lookAt(kFrontEye, {0.80, 0.0, 0.0}); }
inline geometry::Pose sidePose() { return testing::lookAt(kSideEye, kTag); }

}  // namespace rfgrasp::mapping::test
