// A grasp policy for the engine's tests: grasps the -x wall of the open box that holds the
// target in the in-box scenario (configs/scenarios/in-box.yaml: box_0, 0.3 m along x, its wall
// at x = 0.533 running along y), beside the target, with the fingers closing across the wall:
// the box comes up with the target in it. Once the engine reports that grasp as one not to
// repeat (immovable), it refuses and says how many it was shown.
#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class BoxWallGraspPolicy final : public rfgrasp::plugin::test::FixedGraspPolicy {
 protected:
  rfgrasp::plugin::GraspDecision grasp() const override {
    rfgrasp::plugin::GraspDecision d;
    // 3 cm below the rim (0.2 m), 10 cm along the wall from the target (clear of it); the
    // fingers close along the tcp's y axis, which a yaw of a quarter turn points along world x.
    d.p_W = rfgrasp::geometry::Vec3(0.533, 0.08, 0.17);
    d.yaw_rad = rfgrasp::geometry::kPi / 2;
    return d;
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, BoxWallGraspPolicy, rfgrasp::plugin::GraspPolicy,
                      "test_grasp_box_wall", "1.0.0")
