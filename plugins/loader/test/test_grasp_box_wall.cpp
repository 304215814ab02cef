// A grasp policy for the engine's tests: grasps the -x wall of the open box that holds the
// target, beside the target, with the fingers closing across the wall: the box comes up with
// the target in it. Once the engine reports that grasp as one not to repeat (immovable), it
// refuses and says how many it was shown. Built twice:
// - test_grasp_box_wall, for the in-box scenario (configs/scenarios/in-box.yaml: box_0, 0.2 m
//   tall, 0.3 m along x, its wall at x = 0.533 running along y): 3 cm below the rim, 10 cm
//   along the wall from the target, whose tag rises with the box far from the fingers;
// - test_grasp_low_box_wall (TEST_GRASP_LOW_BOX), for the in-low-box scenario (in-low-box.yaml:
//   the same box 0.15 m tall): 5 cm below the rim, the gripper's body above it, 4.5 cm along
//   the wall from the target, whose tag rises 3 cm beside the fingers and 1.6 cm above them, as
//   near as a held item's, while the fingers hold 6 mm of cardboard.
#include "plugins/loader/test/test_grasp_policy.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

#ifdef TEST_GRASP_LOW_BOX
constexpr double kAlongWall_m = 0.025, kHeight_m = 0.10;
constexpr char kName[] = "test_grasp_low_box_wall";
#else
constexpr double kAlongWall_m = 0.08, kHeight_m = 0.17;
constexpr char kName[] = "test_grasp_box_wall";
#endif

class BoxWallGraspPolicy final : public rfgrasp::plugin::test::FixedGraspPolicy {
 protected:
  rfgrasp::plugin::GraspDecision grasp() const override {
    rfgrasp::plugin::GraspDecision d;
    // The fingers close along the tcp's y axis, which a yaw of a quarter turn points along
    // world x.
    d.p_W = rfgrasp::geometry::Vec3(0.533, kAlongWall_m, kHeight_m);
    d.yaw_rad = rfgrasp::geometry::kPi / 2;
    return d;
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_GRASP_POLICY, BoxWallGraspPolicy, rfgrasp::plugin::GraspPolicy,
                      kName, "1.0.0")
