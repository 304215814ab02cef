// Every planner plugin of the project through the SDK's conformance suite.
#include "plugins/conformance/planner_conformance.hpp"

namespace rfgrasp::plugin::testing {
namespace {

std::string pluginPath(const std::string& name) {
  return std::string(RFGRASP_PLUGIN_DIR) + "/lib" + name + ".so";
}
std::string urdfPath() {
  return std::string(RFGRASP_SOURCE_DIR) + "/configs/robots/ur5e_cell.urdf";
}

INSTANTIATE_TEST_SUITE_P(
    Planners, PlannerConformance,
    ::testing::Values(PlannerConformanceParam{"planner_rf_gbsp", pluginPath("planner_rf_gbsp"),
                                              urdfPath(), "{horizon: 5, beta_tag_start: 800}",
                                              "{horizon: 5, velocity_fraction: 2.5}",
                                              "velocity_fraction"},
                      PlannerConformanceParam{"planner_gbsp", pluginPath("planner_gbsp"),
                                              urdfPath(), "{horizon: 4, beta: 500}",
                                              "{horizon: 11}", "horizon"}),
    conformanceName);

}  // namespace
}  // namespace rfgrasp::plugin::testing
