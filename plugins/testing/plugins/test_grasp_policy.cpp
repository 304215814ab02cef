// One scripted grasp policy (scripted_grasp_policies.hpp) as a plugin, for the daemon's e2e
// tests: the build names the class (TEST_POLICY_CLASS, default-constructible) and the plugin's
// name (TEST_POLICY_NAME).
#include "plugins/sdk/plugin_abi.hpp"
#include "plugins/testing/scripted_grasp_policies.hpp"

namespace {
// The low box wall is the box-wall policy built low.
class LowBoxWallGraspPolicy final : public rfgrasp::plugin::testing::BoxWallGraspPolicy {
 public:
  LowBoxWallGraspPolicy() : BoxWallGraspPolicy(true) {}
};
class HighBoxWallGraspPolicy final : public rfgrasp::plugin::testing::BoxWallGraspPolicy {
 public:
  HighBoxWallGraspPolicy() : BoxWallGraspPolicy(false) {}
};
using rfgrasp::plugin::testing::BelowRimGraspPolicy;
using rfgrasp::plugin::testing::BinWallGraspPolicy;
using rfgrasp::plugin::testing::FarGraspPolicy;
using rfgrasp::plugin::testing::OverleaningGraspPolicy;
using rfgrasp::plugin::testing::RefusingGraspPolicy;
}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, TEST_POLICY_CLASS, rfgrasp::plugin::GraspPolicy,
                      TEST_POLICY_NAME, "1.0.0")
