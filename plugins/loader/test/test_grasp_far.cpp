// A grasp policy for the engine's tests: its first decision lies 20 cm off the located tag (on
// the table beside it, far from where the camera looked down), and every later one refuses,
// saying which decision it was. The engine is to look at that site from straight above and ask
// again before it makes such a grasp.
#include <fmt/format.h>

#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class FarGraspPolicy final : public rfgrasp::plugin::test::TestGraspPolicy {
 public:
  rfgrasp::Expected<rfgrasp::plugin::GraspDecision> decide(
      const rfgrasp::plugin::GraspRequest& request) override {
    ++decisions_;
    if (decisions_ > 1) {
      return rfgrasp::fail(rfgrasp::ErrorCode::kUnreachable,
                           fmt::format("test: decision {} refused", decisions_));
    }
    rfgrasp::plugin::GraspDecision d;
    d.p_W = request.tag.p_W + rfgrasp::geometry::Vec3(0.0, 0.2, 0.0);
    d.p_W.z() = 0.02;
    return d;
  }

 private:
  int decisions_ = 0;
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, FarGraspPolicy, rfgrasp::plugin::GraspPolicy,
                      "test_grasp_far", "1.0.0")
