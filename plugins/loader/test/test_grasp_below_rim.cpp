// A grasp policy for the engine's tests: a grasp 1 cm above the table inside the +x wall of the
// open-block scenario's place bin (configs/scenarios/open-block.yaml: x = 0.497, rim at 0.15 m),
// the fingers lined up along the wall, so that the approach's last straight descent, to 12 cm
// above the grasp, puts both fingertips onto the rim: a protective stop on the way to the grasp.
// Once the engine reports any failed grasp, it refuses and says how many it was shown.
#include <fmt/format.h>

#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class BelowRimGraspPolicy final : public rfgrasp::plugin::test::TestGraspPolicy {
 public:
  rfgrasp::Expected<rfgrasp::plugin::GraspDecision> decide(
      const rfgrasp::plugin::GraspRequest& request) override {
    if (!request.failed.empty()) {
      return rfgrasp::fail(rfgrasp::ErrorCode::kUnreachable,
                           fmt::format("test: shown {} failed grasps", request.failed.size()));
    }
    rfgrasp::plugin::GraspDecision d;
    // A yaw of 0 closes the fingers along world y: both lie over the wall's line.
    d.p_W = rfgrasp::geometry::Vec3(0.497, -0.44, 0.01);
    d.yaw_rad = 0.0;
    return d;
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, BelowRimGraspPolicy,
                      rfgrasp::plugin::GraspPolicy, "test_grasp_below_rim", "1.0.0")
