#include "sim/scene/scenario_yaml.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/scene/generator.hpp"

namespace rfgrasp::sim {
namespace {

const std::string kScenarioDir = std::string(RFGRASP_SOURCE_DIR) + "/configs/scenarios/";

void expectPoseNear(const Pose& a, const Pose& b, const std::string& what) {
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-12) << what;
  EXPECT_LT((a.linear() - b.linear()).norm(), 1e-9) << what;
}

void expectScenesEqual(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.task, b.task);
  EXPECT_EQ(a.targets, b.targets);
  EXPECT_TRUE(a.initial_q.isApprox(b.initial_q, 0.0));
  EXPECT_EQ(a.table.x_min_m, b.table.x_min_m);
  EXPECT_EQ(a.table.floor_z_m, b.table.floor_z_m);
  EXPECT_EQ(a.table.color, b.table.color);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const Object& x = a.objects[i];
    const Object& y = b.objects[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.shape, y.shape) << x.name;
    expectPoseNear(x.T_W_O, y.T_W_O, x.name);
    EXPECT_EQ(x.color, y.color);
    EXPECT_EQ(x.mass_kg, y.mass_kg);
    ASSERT_EQ(x.tag.has_value(), y.tag.has_value());
    if (x.tag) {
      EXPECT_EQ(x.tag->epc_hex, y.tag->epc_hex);
      EXPECT_TRUE(x.tag->p_O.isApprox(y.tag->p_O, 0.0));
    }
  }
  auto sameOccluders = [](const std::vector<Occluder>& p, const std::vector<Occluder>& q) {
    ASSERT_EQ(p.size(), q.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(p[i].name, q[i].name);
      EXPECT_EQ(p[i].kind, q[i].kind);
      expectPoseNear(p[i].T_W_O, q[i].T_W_O, p[i].name);
      EXPECT_TRUE(p[i].size_m.isApprox(q[i].size_m, 0.0));
      EXPECT_EQ(p[i].wall_thickness_m, q[i].wall_thickness_m);
      EXPECT_EQ(p[i].material, q[i].material);
      EXPECT_EQ(p[i].color, q[i].color);
      EXPECT_EQ(p[i].mass_kg, q[i].mass_kg);
      EXPECT_EQ(p[i].fixed, q[i].fixed);
    }
  };
  sameOccluders(a.occluders, b.occluders);
  sameOccluders(a.place_bins, b.place_bins);
  ASSERT_EQ(a.covers.size(), b.covers.size());
  for (std::size_t i = 0; i < a.covers.size(); ++i) {
    EXPECT_EQ(a.covers[i].name, b.covers[i].name);
    EXPECT_EQ(a.covers[i].center_x_m, b.covers[i].center_x_m);
    EXPECT_EQ(a.covers[i].size_y_m, b.covers[i].size_y_m);
    EXPECT_EQ(a.covers[i].cells_x, b.covers[i].cells_x);
    EXPECT_EQ(a.covers[i].material, b.covers[i].material);
    EXPECT_EQ(a.covers[i].cell_bottom_z_m, b.covers[i].cell_bottom_z_m);
  }
}

TEST(ScenarioYamlTest, HandWrittenScenariosLoad) {
  for (const char* name : {"open-block.yaml", "in-box.yaml", "under-cover.yaml"}) {
    auto s = loadScenarioFile(kScenarioDir + name);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_FALSE(s->objects.empty()) << name;
    EXPECT_EQ(s->targets.size(), 1u);
  }
  auto cover = loadScenarioFile(kScenarioDir + "under-cover.yaml");
  ASSERT_TRUE(cover);
  ASSERT_EQ(cover->covers.size(), 1u);
  // Draped on load: the sheet rests on the pile in the middle and on the table at its rim.
  const auto& z = cover->covers[0].cell_bottom_z_m;
  ASSERT_EQ(z.size(), 144u);
  EXPECT_GT(*std::max_element(z.begin(), z.end()), 0.09);
  EXPECT_EQ(z.front(), 0.0);
}

TEST(ScenarioYamlTest, RoundTripsHandWrittenAndGeneratedScenes) {
  std::vector<Scene> scenes;
  for (const char* name : {"open-block.yaml", "in-box.yaml", "under-cover.yaml"}) {
    auto s = loadScenarioFile(kScenarioDir + name);
    ASSERT_TRUE(s) << s.error().message;
    scenes.push_back(*s);
  }
  for (ScenarioKind kind : {ScenarioKind::kOcclusion, ScenarioKind::kCover, ScenarioKind::kSort}) {
    GeneratorOptions opt;
    opt.kind = kind;
    opt.num_occluders = kind == ScenarioKind::kCover ? 0 : 2;
    opt.seed = 7;
    auto s = generateScenario(opt);
    ASSERT_TRUE(s) << s.error().message;
    scenes.push_back(*s);
  }
  for (const Scene& original : scenes) {
    const std::string text = toYaml(original);
    auto back = parseScenario(text, "roundtrip.yaml");
    ASSERT_TRUE(back) << back.error().message << "\n" << text;
    expectScenesEqual(original, *back);
    // Writing again gives the same text (a fixed point).
    EXPECT_EQ(toYaml(*back), text);
  }
}

TEST(ScenarioYamlTest, SavesAndLoadsAFile) {
  auto s = loadScenarioFile(kScenarioDir + "in-box.yaml");
  ASSERT_TRUE(s);
  const auto path = (std::filesystem::temp_directory_path() / "rfgrasp_scene_test.yaml").string();
  ASSERT_TRUE(saveScenarioFile(*s, path));
  auto back = loadScenarioFile(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(back) << back.error().message;
  expectScenesEqual(*s, *back);
}

// A minimal valid document, to be broken one entry at a time.
std::string doc(const std::string& objects_extra, const std::string& rest = "") {
  return R"(name: t
initial_q: [0, 0, 0, 0, 0, 0]
targets: [target]
objects:
  - name: target
    shape: box
    size: [0.05, 0.05, 0.05]
    pose: {xyz: [0.6, 0, 0.025]}
    tag: {epc: "3074257BF7194E4000001A85"}
)" + objects_extra +
         rest;
}

std::string errorOf(const std::string& text) {
  auto s = parseScenario(text, "bad.yaml");
  if (s) return "<parsed>";
  return s.error().message;
}

TEST(ScenarioYamlTest, MinimalDocumentParses) {
  auto s = parseScenario(doc(""), "ok.yaml");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->objects.size(), 1u);
}

TEST(ScenarioYamlTest, BadEntriesAreNamedWithTheFile) {
  const std::string second = R"(  - name: b
    shape: box
    pose: {xyz: [0.7, 0, 0.025]}
)";
  EXPECT_EQ(errorOf(doc(second + "    size: [0.05, 0.05]\n")),
            "bad.yaml: objects[1].size: expected a list of 3 numbers");
  EXPECT_EQ(
      errorOf(doc(second + "    size: [0.05, 0.05, 0.5]\n")),
      "bad.yaml: objects[1].size: each side must lie in [0.03, 0.12] m, got [0.05, 0.05, 0.5]");
  EXPECT_EQ(errorOf(doc(second + "    size: [0.05, 0.05, 0.05]\n    colour: [1, 0, 0]\n")),
            "bad.yaml: objects[1].colour: unknown key");
  EXPECT_EQ(errorOf(doc(second + "    size: [0.05, abc, 0.05]\n")),
            "bad.yaml: objects[1].size[1]: expected a finite number");
  EXPECT_EQ(errorOf(doc("  - name: c\n    shape: cone\n")),
            "bad.yaml: objects[1].shape: 'cone' is not one of box, cylinder, sphere");
  EXPECT_EQ(errorOf(doc(second + "    size: [0.05, 0.05, 0.05]\n    tag: {epc: \"30742\"}\n")),
            "bad.yaml: objects[1].tag.epc: must be 24 hexadecimal digits (96 bits), got '30742'");
  EXPECT_EQ(errorOf(doc("", "occluders:\n  - name: o\n    kind: crate\n")),
            "bad.yaml: occluders[0].kind: 'crate' is not one of open_box, wall, bin");
  EXPECT_EQ(errorOf(doc("",
                        "occluders:\n  - name: o\n    kind: wall\n    pose: {xyz: [0.6, 0.3, 0]}\n"
                        "    size: [0.3, 0.01, 0.2]\n    material: wood\n")),
            "bad.yaml: occluders[0].material: 'wood' is not one of cardboard, metal, plastic, "
            "paper, cloth");
  EXPECT_EQ(errorOf(doc("",
                        "covers:\n  - name: c\n    center: [0.6, 0]\n    size: [0.3, 0.3]\n"
                        "    cells: [4, 4]\n    heights: [0, 0]\n")),
            "bad.yaml: covers[0].heights: expected 16 heights (cells_x * cells_y), got 2");
}

TEST(ScenarioYamlTest, MissingAndMalformedDocuments) {
  EXPECT_EQ(errorOf("name: t\ntargets: [x]\n"),
            "bad.yaml: initial_q: missing (a list of 6 numbers)");
  const std::string syntax = errorOf("name: [unclosed\n");
  EXPECT_EQ(syntax.rfind("bad.yaml:", 0), 0u) << syntax;
  EXPECT_NE(syntax.find(":2:"), std::string::npos) << syntax;  // line of the error
  EXPECT_EQ(errorOf("- a\n- b\n"), "bad.yaml: <document>: expected a mapping");
  auto missing = loadScenarioFile("/nonexistent/dir/none.yaml");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("/nonexistent/dir/none.yaml"), std::string::npos);
}

TEST(ScenarioYamlTest, TargetsMustBeTaggedObjects) {
  std::string text = doc(
      "  - name: plain\n    shape: sphere\n    radius: 0.03\n    pose: {xyz: [0.7, 0, 0.03]}\n");
  const auto pos = text.find("targets: [target]");
  text.replace(pos, 17, "targets: [plain]");
  EXPECT_EQ(errorOf(text), "bad.yaml: targets[0]: object 'plain' carries no RFID tag");
}

}  // namespace
}  // namespace rfgrasp::sim
