// A grasp policy for the engine's tests: never finds a safe grasp (kUnreachable), and says how
// many grasps of this task's record it was shown.
#include <fmt/format.h>

#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class RefusingGraspPolicy final : public rfgrasp::plugin::test::TestGraspPolicy {
 public:
  rfgrasp::Expected<rfgrasp::plugin::GraspDecision> decide(
      const rfgrasp::plugin::GraspRequest& request) override {
    return rfgrasp::fail(rfgrasp::ErrorCode::kUnreachable,
                         fmt::format("test refusal (the request carried {} failed grasps)",
                                     request.failed.size()));
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, RefusingGraspPolicy,
                      rfgrasp::plugin::GraspPolicy, "test_grasp_refuser", "1.0.0")
