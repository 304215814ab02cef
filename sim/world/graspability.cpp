#include "sim/world/graspability.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "core/geometry/top_down.hpp"
#include "plugins/sdk/grasp_set.hpp"
#include "sim/world/fixed_clearance.hpp"

namespace rfgrasp::sim {

void keepCellLayout(const CellLayout& layout, const robot::RobotModel& robot,
                    GeneratorOptions& options) {
  options.keep_clear.push_back(
      {layout.set_aside_p_W.x(), layout.set_aside_p_W.y(), kSetAsideClearRadius_m});
  options.reachable = [&robot, home = layout.home_q, approach_m = layout.column_m](
                          const geometry::Vec3& p_W, const Scene& scene) {
    return reachableFromAbove(robot, home, p_W, approach_m) &&
           graspableAmongFixed(robot, home, p_W, approach_m, scene);
  };
}

namespace {

// Over the grasps of an item whose top is at top_W that the policies make (plugin::GraspSet: the
// tcp its depth into the item, never under its lowest height; straight down or leaning by each
// of its leans each way about either axis; 16 yaws over a full turn), at each of `offsets` from the
// top's centre: the largest of each one's least distance between the arm and the fixed bodies down
// its column (each distance capped at beyond_m); -infinity where the arm reaches none of them. A
// grasp is given up at the first pose no further than max(floor_m, the best so far), and the scan
// ends at the first grasp that keeps stop_m.
double bestColumnClearance(const robot::RobotModel& robot, const JointVector& seed_q,
                           const geometry::Vec3& top_W, double approach_m,
                           std::span<const geometry::Vec3> offsets, const FixedClearance& fixed,
                           double beyond_m, double floor_m, double stop_m) {
  const plugin::GraspSet grasps;
  // Down the column from approach_m, as fractions of it.
  constexpr std::array<double, 4> kColumn = {1.0, 0.6, 0.3, 0.0};
  std::vector<geometry::Lean> leans = {{0.0, 0.0}};
  for (double a : grasps.leans_rad) {
    for (double s : {1.0, -1.0}) {
      leans.push_back({s * a, 0.0});
      leans.push_back({0.0, s * a});
    }
  }
  const geometry::Vec3 centre(top_W.x(), top_W.y(),
                              std::max(top_W.z() - grasps.depth_m, grasps.min_tcp_z_m));
  double best = -std::numeric_limits<double>::infinity();
  for (const geometry::Lean& lean : leans) {
    for (const geometry::Vec3& off : offsets) {
      for (int k = 0; k < 16; ++k) {
        const geometry::Pose at = geometry::graspPose(centre + off, k * geometry::kPi / 8, lean);
        JointVector q = seed_q;
        double least = beyond_m;
        bool whole = true;
        for (double f : kColumn) {
          auto next =
              robot.inverseKinematicsNearest(geometry::backAlongTool(at, f * approach_m), q);
          if (next) least = std::min(least, fixed.distance(*next, beyond_m));
          if (!next || least <= std::max(floor_m, best)) {
            whole = false;
            break;
          }
          q = *next;
        }
        if (!whole) continue;
        best = least;
        if (best >= stop_m) return best;
      }
    }
  }
  return best;
}

}  // namespace

bool graspableAmongFixed(const robot::RobotModel& robot, const JointVector& seed_q,
                         const geometry::Vec3& top_W, double approach_m, const Scene& scene) {
  const FixedClearance fixed(scene, robot);
  // At the centre or 1 cm to a side; any distance above 0 will do: the first such grasp ends
  // the scan.
  constexpr double d = 0.01;
  const std::array<geometry::Vec3, 5> offsets = {geometry::Vec3::Zero(), geometry::Vec3(d, 0, 0),
                                                 geometry::Vec3(-d, 0, 0), geometry::Vec3(0, d, 0),
                                                 geometry::Vec3(0, -d, 0)};
  return bestColumnClearance(robot, seed_q, top_W, approach_m, offsets, fixed, 0.01, 0.0,
                             std::numeric_limits<double>::min()) > 0.0;
}

std::optional<double> fixedGraspClearance(const robot::RobotModel& robot, const JointVector& seed_q,
                                          const geometry::Vec3& top_W, double approach_m,
                                          const Scene& scene, double beyond_m) {
  const FixedClearance fixed(scene, robot);
  // Grasp points within 2 cm of the top's centre in x and y, 1 cm apart: the policies grasp
  // anywhere on a top, and the larger ones reach that far (on the smallest, 3 cm across, the
  // outer points lie off it, so the room can come out more than a grasp of it has).
  std::vector<geometry::Vec3> offsets;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) offsets.emplace_back(0.01 * i, 0.01 * j, 0.0);
  }
  const double best =
      bestColumnClearance(robot, seed_q, top_W, approach_m, offsets, fixed, beyond_m,
                          -std::numeric_limits<double>::infinity(), beyond_m);
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

std::optional<double> objectFixedClearance(const CellLayout& layout, const robot::RobotModel& robot,
                                           const Scene& scene, const Object& object) {
  const geometry::Vec3 top =
      object.T_W_O * geometry::Vec3(0, 0, localHalfExtents(object.shape).z());
  return fixedGraspClearance(robot, layout.home_q, top, layout.column_m, scene);
}

bool reachableFromAbove(const robot::RobotModel& robot, const JointVector& seed_q,
                        const geometry::Vec3& p_W, double approach_m) {
  for (int k = 0; k < 8; ++k) {
    geometry::Pose T = geometry::topDownPose(p_W, k * geometry::kPi / 8);
    if (!robot.inverseKinematicsNearest(T, seed_q)) continue;
    T.translation().z() += approach_m;
    if (robot.inverseKinematicsNearest(T, seed_q)) return true;
  }
  return false;
}

}  // namespace rfgrasp::sim
