# End-to-end: start rfgraspd on the simulated cell and talk to it over HTTP like a client.
# daemon_fixture.* is the shared fixture (a daemon per test); the *_e2e_test.cpp files are the
# tests. Every test starts its own daemon, so ctest -j runs them side by side.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(nlohmann_json REQUIRED)
rfgrasp_test(daemon_e2e_test
             SOURCES daemon_fixture.cpp raw_http.cpp task_checks.cpp task_suite.cpp
                     daemon_e2e_test.cpp task_e2e_test.cpp emulated_cell_e2e_test.cpp emulated_suite_e2e_test.cpp
                     plugin_reload_e2e_test.cpp api_guard_e2e_test.cpp hostile_e2e_test.cpp
                     limits_e2e_test.cpp faults_e2e_test.cpp rfgraspctl_e2e_test.cpp
                     dashboard_e2e_test.cpp
             LIBS rfgrasp::http_client rfgrasp::sim_scene Boost::system
                  nlohmann_json::nlohmann_json Eigen3::Eigen)
if(TARGET daemon_e2e_test)
  add_dependencies(daemon_e2e_test rfgraspd rfgraspctl planner_rf_gbsp grasp_rf_dqn
                   test_plugin_wrong_abi test_planner_v1 test_planner_v2 test_planner_bad_selftest test_grasp_refuser
                   test_grasp_bin_wall test_grasp_below_rim test_grasp_box_wall
                   test_grasp_overlean test_grasp_low_box_wall test_grasp_far)
  target_compile_definitions(daemon_e2e_test PRIVATE RFGRASPD_PATH="$<TARGET_FILE:rfgraspd>"
                                                     RFGRASPCTL_PATH="$<TARGET_FILE:rfgraspctl>"
                                                     RFGRASP_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
endif()
