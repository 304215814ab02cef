# Loading plugins (dlopen from private copies, ABI checks) and hot-swappable plugin slots;
# shared by the daemon and the bench tool.
add_library(rfgrasp_plugin_loader plugin_library.cpp guarded_plugin.cpp)
target_link_libraries(rfgrasp_plugin_loader PUBLIC rfgrasp::plugin_sdk ${CMAKE_DL_LIBS}
                                            PRIVATE Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::plugin_loader ALIAS rfgrasp_plugin_loader)

# Test plugins: a minimal planner (v1 and v2), one whose self-test fails, one built for
# another ABI version, and the engine e2e tests' scripted grasp policies (one that always
# refuses, ones that grasp a wall, lean too far or grasp far from where the camera looked).
rfgrasp_add_plugin(test_planner_v1 SOURCES test/test_planner.cpp LIBS rfgrasp::config)
target_compile_definitions(test_planner_v1 PRIVATE TEST_PLANNER_VERSION="1.0.0")
rfgrasp_add_plugin(test_planner_v2 SOURCES test/test_planner.cpp LIBS rfgrasp::config)
target_compile_definitions(test_planner_v2 PRIVATE TEST_PLANNER_VERSION="2.0.0")
rfgrasp_add_plugin(test_planner_bad_selftest SOURCES test/test_planner.cpp LIBS rfgrasp::config)
target_compile_definitions(test_planner_bad_selftest PRIVATE TEST_PLANNER_VERSION="9.9.9"
                                                             TEST_PLANNER_FAIL_SELF_TEST=1)
rfgrasp_add_plugin(test_plugin_wrong_abi SOURCES test/wrong_abi.cpp)
find_package(fmt REQUIRED)
rfgrasp_add_plugin(test_grasp_refuser SOURCES test/test_grasp_refuser.cpp LIBS fmt::fmt)
rfgrasp_add_plugin(test_grasp_bin_wall SOURCES test/test_grasp_bin_wall.cpp LIBS fmt::fmt)
rfgrasp_add_plugin(test_grasp_below_rim SOURCES test/test_grasp_below_rim.cpp LIBS fmt::fmt)
rfgrasp_add_plugin(test_grasp_box_wall SOURCES test/test_grasp_box_wall.cpp LIBS fmt::fmt)
rfgrasp_add_plugin(test_grasp_overlean SOURCES test/test_grasp_overlean.cpp LIBS fmt::fmt)
rfgrasp_add_plugin(test_grasp_far SOURCES test/test_grasp_far.cpp LIBS fmt::fmt)
rfgrasp_add_plugin(test_grasp_low_box_wall SOURCES test/test_grasp_box_wall.cpp LIBS fmt::fmt)
target_compile_definitions(test_grasp_low_box_wall PRIVATE TEST_GRASP_LOW_BOX=1)

rfgrasp_test(plugin_loader_test SOURCES test/plugin_loader_test.cpp test/guarded_plugin_test.cpp
             LIBS rfgrasp::plugin_loader)
if(TARGET plugin_loader_test)
  add_dependencies(plugin_loader_test test_planner_v1 test_planner_v2 test_planner_bad_selftest
                   test_plugin_wrong_abi)
  target_compile_definitions(plugin_loader_test PRIVATE
    RFGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
endif()
