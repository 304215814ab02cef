#pragma once
// The whole arm along a planner's path, against the map. The planners keep the camera and the
// tcp clear of occupied voxels at their waypoints; the forearm, the wrist and the gripper body
// swing between and around them, and the engine checks those before it moves.

#include <string>
#include <vector>

#include "core/belief/clearance_query.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::engine {

/// How many of `waypoints` the arm reaches from q0, moving joint-linearly from one to the next
/// as a trajectory through them does (checked at least every `step_rad` of joint motion), with
/// every collision sphere at least its radius from what `clearance` holds. Spheres whose centre
/// lies outside `box` (the map's extent: the base, or above the tallest thing the map holds)
/// are not checked, since the field is only a bound there. When a waypoint is not reached,
/// `hit` names the link that met something on the way to it.
std::size_t clearPrefix(const robot::RobotModel& robot, const JointVector& q0,
                        const std::vector<JointVector>& waypoints,
                        const belief::ClearanceQuery& clearance, const geometry::Aabb& box,
                        std::string* hit = nullptr, double step_rad = 0.02);

}  // namespace rfgrasp::engine
