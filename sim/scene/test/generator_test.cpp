#include "sim/scene/generator.hpp"

#include <gtest/gtest.h>

#include <set>

#include "sim/scene/nominal_camera.hpp"
#include "sim/scene/scenario_yaml.hpp"
#include "sim/scene/visibility.hpp"

#ifdef RFGRASP_HAVE_ROBOT_MODEL
#include "core/robot/robot_model.hpp"
#endif

namespace rfgrasp::sim {
namespace {

TEST(Sgtin96Test, MatchesTheGs1Example) {
  // GS1 Tag Data Standard example: urn:epc:id:sgtin:0614141.812345.6789, filter 3.
  EXPECT_EQ(sgtin96EpcHex(614141, 812345, 6789, 3), "3074257BF7194E4000001A85");
  EXPECT_EQ(sgtin96EpcHex(614141, 812345, 6790, 3), "3074257BF7194E4000001A86");
}

TEST(NominalCameraTest, DefaultPoseLooksDownAtTheTable) {
  const Pose T_W_C = nominalCameraPose(defaultInitialQ());
  const Vec3 o = T_W_C.translation();
  const Vec3 z = T_W_C.linear().col(2);
  EXPECT_GT(o.z(), 0.5);
  EXPECT_LT(o.z(), 0.7);
  ASSERT_LT(z.z(), -0.8);  // mostly downward
  const Vec3 hit = o - o.z() / z.z() * z;
  EXPECT_NEAR(hit.x(), 0.65, 0.05);
  EXPECT_NEAR(hit.y(), 0.0, 0.05);
}

#ifdef RFGRASP_HAVE_ROBOT_MODEL
TEST(NominalCameraTest, AgreesWithTheUrdf) {
  auto model = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                           "/configs/robots/ur5e_cell.urdf");
  ASSERT_TRUE(model) << model.error().message;
  JointVector q = defaultInitialQ();
  for (int k = 0; k < 4; ++k) {
    q[0] += 0.05 * k;
    q[3] -= 0.03 * k;
    const auto err = geometry::poseError(model->cameraPose(q), nominalCameraPose(q));
    EXPECT_LT(err.translation_m, 1e-6);
    EXPECT_LT(err.rotation_rad, 1e-6);
  }
}
#endif

TEST(GeneratorTest, DeterministicPerSeed) {
  GeneratorOptions opt;
  opt.num_occluders = 3;
  opt.seed = 42;
  auto a = generateScenario(opt);
  auto b = generateScenario(opt);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b);
  EXPECT_EQ(toYaml(*a), toYaml(*b));
  opt.seed = 43;
  auto c = generateScenario(opt);
  ASSERT_TRUE(c);
  EXPECT_NE(toYaml(*a), toYaml(*c));
}

TEST(GeneratorTest, WithoutMetalOccludersNoneIsMetal) {
  GeneratorOptions opt;
  opt.num_occluders = 4;
  opt.num_objects = 13;
  opt.seed = 9406;  // a layout with a metal bin and a metal wall
  auto with = generateScenario(opt);
  ASSERT_TRUE(with) << with.error().message;
  int metal = 0;
  for (const auto& o : with->occluders) metal += o.material == Material::kMetal ? 1 : 0;
  ASSERT_GT(metal, 0);
  opt.metal_occluders = false;
  auto without = generateScenario(opt);
  ASSERT_TRUE(without) << without.error().message;
  EXPECT_EQ(without->occluders.size(), with->occluders.size());
  for (const auto& o : without->occluders) EXPECT_NE(o.material, Material::kMetal) << o.name;
}

// How near an occluder's footprint (its box in the table plane) comes to (x, y).
double footprintDistance(const Occluder& o, double x, double y) {
  const Vec3 local = o.T_W_O.inverse() * Vec3(x, y, 0.0);
  const Eigen::Vector2d out =
      (local.head<2>().cwiseAbs() - 0.5 * o.size_m.head<2>()).cwiseMax(Eigen::Vector2d::Zero());
  return out.norm();
}

TEST(GeneratorTest, KeepsClearAreasClear) {
  // The paper's densest setting, with the table's far corner kept for setting items aside.
  const ClearArea corner{0.35, 0.5, 0.15};
  int covered_without = 0;
  for (std::uint64_t seed = 9500; seed < 9510; ++seed) {
    GeneratorOptions opt;
    opt.num_occluders = 5;
    opt.seed = seed;
    auto free_layout = generateScenario(opt);
    ASSERT_TRUE(free_layout) << free_layout.error().message;
    for (const auto& o : free_layout->occluders) {
      covered_without += footprintDistance(o, corner.x_m, corner.y_m) < corner.radius_m ? 1 : 0;
    }
    opt.keep_clear = {corner};
    auto kept = generateScenario(opt);
    ASSERT_TRUE(kept) << kept.error().message;
    std::vector<Occluder> all = kept->occluders;
    all.insert(all.end(), kept->place_bins.begin(), kept->place_bins.end());
    for (const auto& o : all) {
      EXPECT_GE(footprintDistance(o, corner.x_m, corner.y_m), corner.radius_m)
          << "seed " << seed << ": " << o.name;
    }
    for (const auto& obj : kept->objects) {
      EXPECT_GE(
          (obj.T_W_O.translation().head<2>() - Eigen::Vector2d(corner.x_m, corner.y_m)).norm(),
          corner.radius_m)
          << "seed " << seed << ": " << obj.name;
    }
  }
  EXPECT_GT(covered_without, 0) << "no layout reached the corner anyway: the test shows nothing";
}

TEST(GeneratorTest, TheTargetGoesOnlyWhereTheReachCheckSaysWithTheLayoutPlacedSoFar) {
  for (std::uint64_t seed = 9300; seed < 9305; ++seed) {
    GeneratorOptions opt;
    opt.num_occluders = 3;
    opt.seed = seed;
    auto free_layout = generateScenario(opt);
    ASSERT_TRUE(free_layout) << free_layout.error().message;
    const Object* first = free_layout->findObject("target");
    ASSERT_NE(first, nullptr);
    // Nowhere within 5 cm of where the target went without the check; the check is asked with
    // the occluders and the bin placed.
    const Eigen::Vector2d before = first->T_W_O.translation().head<2>();
    std::size_t occluders_seen = 0;
    opt.reachable = [&](const Vec3& p_W, const Scene& scene) {
      occluders_seen = scene.occluders.size();
      return (p_W.head<2>() - before).norm() > 0.05 && !scene.place_bins.empty();
    };
    auto checked = generateScenario(opt);
    ASSERT_TRUE(checked) << checked.error().message;
    EXPECT_EQ(occluders_seen, 3u) << "seed " << seed;
    const Object* t = checked->findObject("target");
    ASSERT_NE(t, nullptr);
    EXPECT_GT((t->T_W_O.translation().head<2>() - before).norm(), 0.05) << "seed " << seed;
  }
}

TEST(GeneratorTest, RejectsImpossibleOptions) {
  GeneratorOptions opt;
  opt.num_occluders = 6;
  auto r = generateScenario(opt);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  opt.num_occluders = 1;
  opt.initial_q[0] = 0.0;  // the arm faces away from the table
  r = generateScenario(opt);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("does not look at the table"), std::string::npos);
}

// Every object rests on the table or on something, and no two objects' boxes overlap.
void expectPlausible(const Scene& s) {
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const auto a = worldBounds(s.objects[i].shape, s.objects[i].T_W_O);
    EXPECT_GE(a.min.z(), -1e-9) << s.objects[i].name;
    for (std::size_t j = i + 1; j < s.objects.size(); ++j) {
      const auto b = worldBounds(s.objects[j].shape, s.objects[j].T_W_O);
      const bool overlap = (a.min.array() < b.max.array() - 1e-6).all() &&
                           (b.min.array() < a.max.array() - 1e-6).all();
      EXPECT_FALSE(overlap) << s.name << ": " << s.objects[i].name << " and " << s.objects[j].name;
    }
  }
}

TEST(GeneratorTest, PaperSettingsHideTheTarget) {
  for (int m = 0; m <= 5; ++m) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      GeneratorOptions opt;
      opt.num_occluders = m;
      opt.seed = seed;
      auto s = generateScenario(opt);
      ASSERT_TRUE(s) << "M=" << m << " seed " << seed << ": " << s.error().message;
      EXPECT_EQ(static_cast<int>(s->occluders.size()), m);
      EXPECT_EQ(static_cast<int>(s->objects.size()), paperObjectCount(m));
      ASSERT_EQ(s->targets, std::vector<std::string>{"target"});
      expectPlausible(*s);
      if (m == 0 && paperObjectCount(m) == 1) continue;
      const Pose T_W_C = nominalCameraPose(s->initial_q);
      const auto v = estimateVisibility(*s, 0, T_W_C, opt.intrinsics);
      EXPECT_GT(v.visible, 0) << s->name;        // partly in sight
      EXPECT_LT(v.fraction(), 0.86) << s->name;  // and partly hidden
    }
  }
}

// The open box or bin that holds the target, or null (a wall's region, or none).
const Occluder* containerOf(const Scene& s, const Object& o) {
  for (const Occluder& occ : s.occluders) {
    if (occ.kind == OccluderKind::kWall) continue;
    const Vec3 p = o.T_W_O.translation();
    if (footprintDistance(occ, p.x(), p.y()) == 0.0) return &occ;
  }
  return nullptr;
}

TEST(GeneratorTest, TargetsAnywhereLieInEveryRegionAndStayPartlyHidden) {
  int in_view = 0, elsewhere = 0, checked = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    GeneratorOptions opt;
    opt.num_occluders = 3;
    opt.seed = seed;
    opt.target_region = TargetRegion::kAnyOccluded;
    auto s = generateScenario(opt);
    ASSERT_TRUE(s) << "seed " << seed << ": " << s.error().message;
    expectPlausible(*s);
    const Object& target = *s->findObject("target");
    // The occluder made where the camera looks is named *_0; the target's is the nearest.
    const Occluder* nearest = &s->occluders.front();
    for (const Occluder& occ : s->occluders) {
      const Vec3 p = target.T_W_O.translation();
      if (footprintDistance(occ, p.x(), p.y()) < footprintDistance(*nearest, p.x(), p.y())) {
        nearest = &occ;
      }
    }
    const bool first = nearest->name.ends_with("_0");
    (first ? in_view : elsewhere) += 1;
    const Occluder* box = containerOf(*s, target);
    if (first || box == nullptr) continue;
    // In a box away from the initial view: the initial camera moved over the box sees part.
    Pose T_W_C = nominalCameraPose(s->initial_q);
    const Vec3 o = T_W_C.translation(), z = T_W_C.linear().col(2);
    const Vec3 focus = o - o.z() / z.z() * z;
    T_W_C.translation().head<2>() += box->T_W_O.translation().head<2>() - focus.head<2>();
    const auto v = estimateVisibility(*s, 0, T_W_C, opt.intrinsics);
    EXPECT_GT(v.visible, 0) << s->name;
    EXPECT_LT(v.fraction(), 0.86) << s->name;
    ++checked;
  }
  EXPECT_GT(in_view, 0);
  EXPECT_GT(elsewhere, in_view);  // two regions of three lie outside the first view
  EXPECT_GT(checked, 0);

  // By default the target is always where the camera looks.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    GeneratorOptions opt;
    opt.num_occluders = 3;
    opt.seed = seed;
    auto s = generateScenario(opt);
    ASSERT_TRUE(s) << s.error().message;
    const Vec3 p = s->findObject("target")->T_W_O.translation();
    double best = 1e9;
    std::string name;
    for (const Occluder& occ : s->occluders) {
      if (footprintDistance(occ, p.x(), p.y()) < best) {
        best = footprintDistance(occ, p.x(), p.y());
        name = occ.name;
      }
    }
    EXPECT_TRUE(name.ends_with("_0")) << s->name << ": nearest occluder " << name;
  }
}

TEST(GeneratorTest, FullOcclusionHidesTheWholeTarget) {
  GeneratorOptions opt;
  opt.num_occluders = 2;
  opt.occlusion = TargetOcclusion::kFull;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    opt.seed = seed;
    auto s = generateScenario(opt);
    ASSERT_TRUE(s) << s.error().message;
    const auto v = estimateVisibility(*s, 0, nominalCameraPose(s->initial_q), opt.intrinsics);
    EXPECT_EQ(v.visible, 0);
  }
}

TEST(GeneratorTest, GeneralizedTasks) {
  GeneratorOptions opt;
  opt.seed = 5;
  opt.kind = ScenarioKind::kCover;
  auto cover = generateScenario(opt);
  ASSERT_TRUE(cover) << cover.error().message;
  EXPECT_GE(cover->objects.size(), 21u);  // the target and 20+ distractors
  ASSERT_EQ(cover->covers.size(), 1u);
  expectPlausible(*cover);
  EXPECT_EQ(
      estimateVisibility(*cover, 0, nominalCameraPose(cover->initial_q), opt.intrinsics).visible,
      0);

  opt.kind = ScenarioKind::kTwoBoxes;
  auto boxes = generateScenario(opt);
  ASSERT_TRUE(boxes) << boxes.error().message;
  ASSERT_EQ(boxes->occluders.size(), 2u);
  EXPECT_EQ(boxes->objects.size(), 10u);
  EXPECT_EQ(boxes->covers.size(), 1u);
  expectPlausible(*boxes);

  opt.kind = ScenarioKind::kSort;
  opt.num_occluders = 1;
  auto sort = generateScenario(opt);
  ASSERT_TRUE(sort) << sort.error().message;
  EXPECT_EQ(sort->task, TaskKind::kSort);
  ASSERT_EQ(sort->targets.size(), 3u);
  ASSERT_FALSE(sort->place_bins.empty());
  expectPlausible(*sort);
  // One class: the same GTIN (header, filter, partition, company, item) and different serials.
  std::set<std::string> gtin_parts, epcs;
  for (const std::string& name : sort->targets) {
    const Object* o = sort->findObject(name);
    ASSERT_NE(o, nullptr);
    ASSERT_TRUE(o->tag);
    // The first 58 bits (header .. item reference) span 14.5 hex digits; compare 14 digits
    // plus the top two bits of the 15th.
    const std::string& epc = o->tag->epc_hex;
    const int nibble = std::stoi(epc.substr(14, 1), nullptr, 16);
    gtin_parts.insert(epc.substr(0, 14) + std::to_string(nibble >> 2));
    epcs.insert(epc);
    EXPECT_EQ(o->shape, sort->findObject(sort->targets[0])->shape);
  }
  EXPECT_EQ(gtin_parts.size(), 1u);
  EXPECT_EQ(epcs.size(), 3u);
}

}  // namespace
}  // namespace rfgrasp::sim
