// A grasp policy for the engine's tests: grasps the wall of the place bin of the open-block
// scenario (configs/scenarios/open-block.yaml: its +x wall, at x = 0.497, runs along y), with the
// fingers closing across it, so that the lift is stopped by something fixed. Once the engine
// reports such a grasp as immovable, it refuses and says how many it was shown.
#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class BinWallGraspPolicy final : public rfgrasp::plugin::test::FixedGraspPolicy {
 protected:
  rfgrasp::plugin::GraspDecision grasp() const override {
    rfgrasp::plugin::GraspDecision d;
    // 3 cm below the rim (0.15 m), the pads straddling the 6 mm wall; the fingers close along
    // the tcp's y axis, which a yaw of a quarter turn points along world x, across the wall.
    d.p_W = rfgrasp::geometry::Vec3(0.497, -0.44, 0.12);
    d.yaw_rad = rfgrasp::geometry::kPi / 2;
    return d;
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, BinWallGraspPolicy, rfgrasp::plugin::GraspPolicy,
                      "test_grasp_bin_wall", "1.0.0")
