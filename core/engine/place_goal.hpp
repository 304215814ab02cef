#pragma once
// Where a placed tag is to be found, and whether a fix puts it there: the engine locates every
// tag it puts down, and a drop counts once the tag is found at its goal (the paper's sort ends
// once every target is located in the bin).

#include <string>

#include "core/geometry/pose.hpp"
#include "core/rf/localizer.hpp"

namespace rfgrasp::engine {

/// Within radius_m of p_W across, and no higher than top_z_m.
struct PlaceGoal {
  geometry::Vec3 p_W = geometry::Vec3::Zero();
  double radius_m = 0.0;
  double top_z_m = 0.0;
  std::string name;  ///< for events and messages ("bin place_bin", "[0.500 0.100 0.050]")
};

/// A bin's goal: within `reach_m` of its drop point across, below it.
PlaceGoal binGoal(const std::string& bin_name, const geometry::Vec3& drop_W, double reach_m);

/// A place position's goal: within `reach_m` of it across, and no more than that above it.
PlaceGoal positionGoal(const geometry::Vec3& p_W, double reach_m);

/// Whether `fix` puts its tag at `goal`, `sigmas` of its rms sigma given to it both ways.
bool atGoal(const rf::TagEstimate& fix, const PlaceGoal& goal, double sigmas);

}  // namespace rfgrasp::engine
