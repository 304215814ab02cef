#include <gtest/gtest.h>

#include <filesystem>

#include "plugins/loader/plugin_library.hpp"
#include "plugins/loader/plugin_slot.hpp"

namespace rfgrasp::plugin {
namespace {

std::string pluginPath(const std::string& name) {
  return std::string(RFGRASP_TEST_PLUGIN_DIR) + "/lib" + name + ".so";
}

class PluginLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    copy_dir_ = (std::filesystem::temp_directory_path() /
                 ("rfgrasp-loader-test-" +
                  std::to_string(::testing::UnitTest::GetInstance()->random_seed())))
                    .string();
    snapshot_.q = JointVector::Constant(0.1);
  }
  PlanResult planWith(Planner& p) {
    PlanRequest req;
    req.snapshot = &snapshot_;
    return p.plan(req);
  }
  std::string copy_dir_;
  belief::WorldSnapshot snapshot_;
};

TEST_F(PluginLoaderTest, LoadsDescriptorAndCreatesInstances) {
  auto lib = PluginLibrary::open(pluginPath("test_planner_v1"), RFGRASP_PLUGIN_PLANNER, copy_dir_);
  ASSERT_TRUE(lib) << lib.error().message;
  EXPECT_EQ((*lib)->info().name, "test_planner");
  EXPECT_EQ((*lib)->info().version, "1.0.0");
  EXPECT_EQ((*lib)->info().kind, "planner");
  EXPECT_NE((*lib)->info().build_id.find("test_planner_v1@"), std::string::npos);
  auto planner = (*lib)->createPlanner();
  ASSERT_TRUE(planner);
  EXPECT_EQ(planWith(**planner).message, "1.0.0");
  EXPECT_FALSE((*lib)->createGraspPolicy());
}

TEST_F(PluginLoaderTest, WrongAbiIsRefusedNamingBothVersions) {
  auto lib =
      PluginLibrary::open(pluginPath("test_plugin_wrong_abi"), RFGRASP_PLUGIN_PLANNER, copy_dir_);
  ASSERT_FALSE(lib);
  const std::string expect =
      "built for plugin ABI " + std::to_string(RFGRASP_PLUGIN_ABI_VERSION + 41) +
      " but this host speaks ABI " + std::to_string(RFGRASP_PLUGIN_ABI_VERSION);
  EXPECT_NE(lib.error().message.find(expect), std::string::npos) << lib.error().message;
}

TEST_F(PluginLoaderTest, WrongKindAndMissingFileAreErrors) {
  auto kind =
      PluginLibrary::open(pluginPath("test_planner_v1"), RFGRASP_PLUGIN_GRASP_POLICY, copy_dir_);
  ASSERT_FALSE(kind);
  EXPECT_NE(kind.error().message.find("is a planner plugin, but a grasp_policy was expected"),
            std::string::npos)
      << kind.error().message;
  auto missing = PluginLibrary::open("/nonexistent/libx.so", RFGRASP_PLUGIN_PLANNER, copy_dir_);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  // A file that is not a shared object at all.
  auto junk = PluginLibrary::open(std::string(RFGRASP_SOURCE_DIR) + "/README.md",
                                  RFGRASP_PLUGIN_PLANNER, copy_dir_);
  ASSERT_FALSE(junk);
  EXPECT_NE(junk.error().message.find("not a loadable plugin"), std::string::npos);
}

TEST_F(PluginLoaderTest, LibraryIsUnloadedWhenLastInstanceGoes) {
  std::string loaded;
  std::shared_ptr<Planner> planner;
  {
    auto lib =
        PluginLibrary::open(pluginPath("test_planner_v1"), RFGRASP_PLUGIN_PLANNER, copy_dir_);
    ASSERT_TRUE(lib);
    loaded = (*lib)->info().loaded_path;
    planner = *(*lib)->createPlanner();
  }
  // The instance keeps its library mapped after the library handle is dropped...
  EXPECT_TRUE(isMapped(loaded));
  EXPECT_EQ(planWith(*planner).message, "1.0.0");
  planner.reset();
  // ... and once it is gone, dlclose really unmaps it (no STB_GNU_UNIQUE pins it) and the
  // private copy is deleted.
  EXPECT_FALSE(isMapped(loaded));
  EXPECT_FALSE(std::filesystem::exists(loaded));
}

TEST_F(PluginLoaderTest, SlotHotSwapsDrainsAndKeepsOldOnFailure) {
  PlannerSlot slot("planner", RFGRASP_PLUGIN_PLANNER, copy_dir_);
  auto setup = [](Planner& p) { return p.configure(PlannerContext{}, "{horizon: 3}"); };
  ASSERT_TRUE(slot.load(pluginPath("test_planner_v1"), setup));
  auto in_flight = slot.acquire();  // a call running on v1 during the reload
  const std::string v1_copy = slot.current()->loaded_path;

  auto v2 = slot.load(pluginPath("test_planner_v2"), setup);
  ASSERT_TRUE(v2) << v2.error().message;
  EXPECT_EQ(v2->version, "2.0.0");
  EXPECT_EQ(planWith(*slot.acquire()).message, "2.0.0");
  EXPECT_EQ(planWith(*in_flight).message, "1.0.0");  // the old call finishes on v1
  EXPECT_EQ(planWith(*in_flight).waypoints.size(), 3u);
  EXPECT_TRUE(isMapped(v1_copy));
  in_flight.reset();
  EXPECT_FALSE(isMapped(v1_copy));  // drained, then unloaded

  // A failing self-test keeps v2 and says why.
  auto bad = slot.load(pluginPath("test_planner_bad_selftest"), setup);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("failed at self_test: canned problem gave a wrong answer; "
                                     "keeping test_planner 2.0.0"),
            std::string::npos)
      << bad.error().message;
  EXPECT_EQ(slot.current()->version, "2.0.0");
  // A bad parameter fails at configure, also keeping v2.
  auto bad_param = slot.load(pluginPath("test_planner_v1"), [](Planner& p) {
    return p.configure(PlannerContext{}, "{horizon: 0}");
  });
  ASSERT_FALSE(bad_param);
  EXPECT_NE(bad_param.error().message.find("failed at configure: params: horizon: expected a "
                                           "number in [1, 50], got '0'"),
            std::string::npos)
      << bad_param.error().message;
  // And a wrong ABI at open.
  EXPECT_FALSE(slot.load(pluginPath("test_plugin_wrong_abi"), setup));

  const auto history = slot.history();
  ASSERT_EQ(history.size(), 5u);
  EXPECT_TRUE(history[0].ok);
  EXPECT_FALSE(history[0].from.has_value());
  EXPECT_TRUE(history[1].ok);
  EXPECT_EQ(history[1].from->version, "1.0.0");
  EXPECT_EQ(history[1].to->version, "2.0.0");
  EXPECT_EQ(history[1].old_in_flight, 1);
  EXPECT_EQ(history[2].stage, "self_test");
  EXPECT_EQ(history[3].stage, "configure");
  EXPECT_EQ(history[4].stage, "open");
}

}  // namespace
}  // namespace rfgrasp::plugin
