#include "core/engine/place_goal.hpp"

#include <fmt/format.h>

#include "core/rf/locate.hpp"

namespace rfgrasp::engine {

PlaceGoal binGoal(const std::string& bin_name, const geometry::Vec3& drop_W, double reach_m) {
  return {drop_W, reach_m, drop_W.z(), "bin " + bin_name};
}

PlaceGoal positionGoal(const geometry::Vec3& p_W, double reach_m) {
  return {p_W, reach_m, p_W.z() + reach_m,
          fmt::format("[{:.3f} {:.3f} {:.3f}]", p_W.x(), p_W.y(), p_W.z())};
}

bool atGoal(const rf::TagEstimate& fix, const PlaceGoal& goal, double sigmas) {
  const double slack = sigmas * rf::rmsSigma(fix);
  return (fix.p_W - goal.p_W).head<2>().norm() <= goal.radius_m + slack &&
         fix.p_W.z() <= goal.top_z_m + slack;
}

}  // namespace rfgrasp::engine
