// A grasp policy for the engine's tests: a grasp leaning further than the engine executes
// (plugin::kMaxGraspTilt_rad), on the open-block scenario's target. Its tilt and its pitch are
// each within the limit; together they tip the tool's axis 0.69 rad from the vertical.
#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class OverleaningGraspPolicy final : public rfgrasp::plugin::test::TestGraspPolicy {
 public:
  rfgrasp::Expected<rfgrasp::plugin::GraspDecision> decide(
      const rfgrasp::plugin::GraspRequest&) override {
    rfgrasp::plugin::GraspDecision d;
    d.p_W = rfgrasp::geometry::Vec3(0.66, 0.0, 0.03);
    d.tilt_rad = 0.5;
    d.pitch_rad = 0.5;
    return d;
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, OverleaningGraspPolicy,
                      rfgrasp::plugin::GraspPolicy, "test_grasp_overlean", "1.0.0")
