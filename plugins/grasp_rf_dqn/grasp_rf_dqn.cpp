// grasp_rf_dqn: the RF-Grasp policy (paper §V): RF binary mask and RF kernel at the tag's
// location, the fully convolutional Q-network of dqn_core.
#include "plugins/dqn_core/dqn_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {
class RfDqnGraspPolicy final : public rfgrasp::dqn::DqnGraspPolicy {
 public:
  RfDqnGraspPolicy() : DqnGraspPolicy(rfgrasp::dqn::AttentionKind::kRf, "grasp_rf_dqn.pt") {}
};
}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, RfDqnGraspPolicy, rfgrasp::plugin::GraspPolicy,
                      "grasp_rf_dqn", "1.0.0")
