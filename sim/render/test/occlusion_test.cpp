// Cross-checks the generator with the renderer: from the scenario's initial camera, the target
// shows fewer pixels in the full scene than when rendered alone on the table.

#include <gtest/gtest.h>

#include "sim/render/renderer.hpp"
#include "sim/scene/generator.hpp"
#include "sim/scene/nominal_camera.hpp"
#include "sim/scene/scenario_yaml.hpp"

#ifdef RFGRASP_HAVE_ROBOT_MODEL
#include "core/robot/robot_model.hpp"
#endif

namespace rfgrasp::sim {
namespace {

class OcclusionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto r = Renderer::create();
    ASSERT_TRUE(r) << r.error().message;
    renderer_.emplace(std::move(*r));
#ifdef RFGRASP_HAVE_ROBOT_MODEL
    auto model = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                             "/configs/robots/ur5e_cell.urdf");
    ASSERT_TRUE(model) << model.error().message;
    model_.emplace(std::move(*model));
#endif
  }

  Pose cameraPose(const JointVector& q) const {
#ifdef RFGRASP_HAVE_ROBOT_MODEL
    return model_->cameraPose(q);
#else
    return nominalCameraPose(q);
#endif
  }

  struct Counts {
    int in_scene = 0;
    int alone = 0;
  };
  Counts targetPixels(const Scene& s, const std::string& target) {
    std::size_t index = 0;
    while (s.objects[index].name != target) ++index;
    const Pose T_W_C = cameraPose(s.initial_q);
    RenderOptions opt;
    std::vector<std::int32_t> labels;
    renderer_->setScene(scenePrimitives(s));
    renderer_->render(T_W_C, K_, opt, rng_, &labels);
    Counts c;
    c.in_scene = countLabel(labels, static_cast<std::int32_t>(index));
    renderer_->setScene(isolatedObjectPrimitives(s, index));
    renderer_->render(T_W_C, K_, opt, rng_, &labels);
    c.alone = countLabel(labels, static_cast<std::int32_t>(index));
    return c;
  }

  std::optional<Renderer> renderer_;
#ifdef RFGRASP_HAVE_ROBOT_MODEL
  std::optional<robot::RobotModel> model_;
#endif
  hw::CameraIntrinsics K_;
  std::mt19937_64 rng_{5};
};

TEST_F(OcclusionTest, GeneratedTargetsArePartlyOccludedFromTheInitialCamera) {
  for (int m = 1; m <= 5; ++m) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      GeneratorOptions opt;
      opt.num_occluders = m;
      opt.seed = seed;
      opt.camera_pose = [this](const JointVector& q) { return cameraPose(q); };
      auto s = generateScenario(opt);
      ASSERT_TRUE(s) << s.error().message;
      const Counts c = targetPixels(*s, "target");
      EXPECT_GT(c.alone, 100) << s->name << ": the target must lie in the camera's view";
      EXPECT_GT(c.in_scene, 0) << s->name << ": partial occlusion leaves some of it in sight";
      EXPECT_LT(c.in_scene, 0.9 * c.alone) << s->name;
    }
  }
}

TEST_F(OcclusionTest, FullyOccludedTargetsAreHidden) {
  GeneratorOptions opt;
  opt.camera_pose = [this](const JointVector& q) { return cameraPose(q); };
  for (ScenarioKind kind :
       {ScenarioKind::kOcclusion, ScenarioKind::kCover, ScenarioKind::kTwoBoxes}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      opt.kind = kind;
      opt.num_occluders = 2;
      opt.occlusion = TargetOcclusion::kFull;
      opt.seed = seed;
      auto s = generateScenario(opt);
      ASSERT_TRUE(s) << s.error().message;
      const Counts c = targetPixels(*s, "target");
      EXPECT_GT(c.alone, 100) << s->name;
      EXPECT_LT(c.in_scene, 0.03 * c.alone) << s->name;
    }
  }
}

TEST_F(OcclusionTest, HandWrittenInBoxScenarioHidesMostOfTheTarget) {
  auto s = loadScenarioFile(std::string(RFGRASP_SOURCE_DIR) + "/configs/scenarios/in-box.yaml");
  ASSERT_TRUE(s) << s.error().message;
  const Counts c = targetPixels(*s, "target");
  EXPECT_GT(c.alone, 100);
  EXPECT_LT(c.in_scene, 0.6 * c.alone);
}

}  // namespace
}  // namespace rfgrasp::sim
