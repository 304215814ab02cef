// A grasp policy for the engine's tests: grasps the -x wall of the low open box in the
// in-low-box scenario (configs/scenarios/in-low-box.yaml: box_0, 0.15 m tall, its wall at
// x = 0.533 running along y) 4.5 cm along it from the target, the fingers closing across the
// wall: they hold 6 mm of cardboard, and the box comes up with the target in it, its tag 3 cm
// beside the fingers and 1.6 cm above them. Once the engine reports that grasp as one not to
// repeat (immovable), it refuses and says how many it was shown.
#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class LowBoxWallGraspPolicy final : public rfgrasp::plugin::test::FixedGraspPolicy {
 protected:
  rfgrasp::plugin::GraspDecision grasp() const override {
    rfgrasp::plugin::GraspDecision d;
    // 5 cm below the rim (0.15 m), the gripper's body above it; the fingers close along the tcp's y
    // axis, which a yaw of a quarter turn points along world x.
    d.p_W = rfgrasp::geometry::Vec3(0.533, 0.025, 0.10);
    d.yaw_rad = rfgrasp::geometry::kPi / 2;
    return d;
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, LowBoxWallGraspPolicy,
                      rfgrasp::plugin::GraspPolicy, "test_grasp_low_box_wall", "1.0.0")
