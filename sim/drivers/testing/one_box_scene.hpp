#pragma once
// The scene the simulated cell's tests, its protocol emulators' tests and the drivers' tests
// share: one tagged 5 cm box on the table at (0.7, 0.1), the arm above it with the wrist camera
// looking straight down from about 0.5 m.

#include <string>

#include "core/geometry/pose.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim::testing {

inline constexpr const char* kOneBoxEpc = "3034257BF7194E4000000001";

inline Scene oneBoxScene(std::string name) {
  Object o;
  o.name = "target";
  o.shape = Box{geometry::Vec3(0.05, 0.05, 0.05)};
  o.T_W_O = geometry::poseFromXyzRpy({0.7, 0.1, 0.025}, {0, 0, 0});
  o.color = Rgb{0.1, 0.8, 0.1};
  o.tag = RfidTag{kOneBoxEpc, geometry::Vec3(0, 0, 0.025)};
  Scene scene;
  scene.objects.push_back(o);
  scene.targets.push_back("target");
  scene.name = std::move(name);
  scene.initial_q << geometry::kPi, -1.2, 1.0, -1.37, -1.57, 0.0;
  return scene;
}

}  // namespace rfgrasp::sim::testing
