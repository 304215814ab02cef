// grasp_color_dqn: the baseline (Yang et al., RA-L 2020): the same Q-network with colour
// attention (mask and kernel at the target colour's pixels when seen, none otherwise).
#include "plugins/dqn_core/dqn_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {
class ColorDqnGraspPolicy final : public rfgrasp::dqn::DqnGraspPolicy {
 public:
  ColorDqnGraspPolicy()
      : DqnGraspPolicy(rfgrasp::dqn::AttentionKind::kColor, "grasp_color_dqn.pt") {}
};
}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, ColorDqnGraspPolicy,
                      rfgrasp::plugin::GraspPolicy, "grasp_color_dqn", "1.0.0")
