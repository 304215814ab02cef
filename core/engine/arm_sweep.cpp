#include "core/engine/arm_sweep.hpp"

#include <algorithm>
#include <cmath>

namespace rfgrasp::engine {

std::size_t clearPrefix(const robot::RobotModel& robot, const JointVector& q0,
                        const std::vector<JointVector>& waypoints,
                        const belief::ClearanceQuery& clearance, const geometry::Aabb& box,
                        std::string* hit, double step_rad) {
  JointVector from = q0;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const JointVector& to = waypoints[i];
    const int steps =
        std::max(1, static_cast<int>(std::ceil((to - from).cwiseAbs().maxCoeff() / step_rad)));
    for (int k = 1; k <= steps; ++k) {
      const JointVector q = from + (to - from) * (static_cast<double>(k) / steps);
      for (const robot::PlacedSphere& s : robot.placedSpheres(q)) {
        if (!box.contains(s.center_W) || clearance.distance(s.center_W) >= s.radius_m) continue;
        if (hit != nullptr) *hit = s.link;
        return i;
      }
    }
    from = to;
  }
  return waypoints.size();
}

}  // namespace rfgrasp::engine
