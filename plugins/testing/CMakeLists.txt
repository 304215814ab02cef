# Test support for the plugin kinds: scripted planners and grasp policies that the engine's
# in-process tests use directly and the daemon's e2e tests load as plugins (built here), and a
# plugin built for another ABI version.
find_package(fmt REQUIRED)
add_library(rfgrasp_plugin_testing INTERFACE)
target_link_libraries(rfgrasp_plugin_testing INTERFACE rfgrasp::plugin_sdk fmt::fmt)
add_library(rfgrasp::plugin_testing ALIAS rfgrasp_plugin_testing)

# The scripted planner: v1 and v2, and one whose self-test fails.
rfgrasp_add_plugin(test_planner_v1 SOURCES plugins/test_planner.cpp
                   LIBS rfgrasp::plugin_testing rfgrasp::config)
target_compile_definitions(test_planner_v1 PRIVATE TEST_PLANNER_VERSION="1.0.0")
rfgrasp_add_plugin(test_planner_v2 SOURCES plugins/test_planner.cpp
                   LIBS rfgrasp::plugin_testing rfgrasp::config)
target_compile_definitions(test_planner_v2 PRIVATE TEST_PLANNER_VERSION="2.0.0")
rfgrasp_add_plugin(test_planner_bad_selftest SOURCES plugins/test_planner.cpp
                   LIBS rfgrasp::plugin_testing rfgrasp::config)
target_compile_definitions(test_planner_bad_selftest PRIVATE TEST_PLANNER_VERSION="9.9.9"
                                                             TEST_PLANNER_FAIL_SELF_TEST=1)
rfgrasp_add_plugin(test_plugin_wrong_abi SOURCES plugins/wrong_abi.cpp)

# The scripted grasp policies: plugin name and class.
set(test_policies
    test_grasp_refuser RefusingGraspPolicy
    test_grasp_bin_wall BinWallGraspPolicy
    test_grasp_below_rim BelowRimGraspPolicy
    test_grasp_box_wall HighBoxWallGraspPolicy
    test_grasp_low_box_wall LowBoxWallGraspPolicy
    test_grasp_overlean OverleaningGraspPolicy
    test_grasp_far FarGraspPolicy)
while(test_policies)
  list(POP_FRONT test_policies name class)
  rfgrasp_add_plugin(${name} SOURCES plugins/test_grasp_policy.cpp LIBS rfgrasp::plugin_testing)
  target_compile_definitions(${name} PRIVATE TEST_POLICY_CLASS=${class}
                                             TEST_POLICY_NAME="${name}")
endwhile()
