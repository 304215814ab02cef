# Planner plugins as the daemon loads them: the SDK conformance suite for every planner plugin,
# and the RF planner's behaviour against the baseline on canned scenes.
set(rfgrasp_planner_plugins planner_rf_gbsp planner_gbsp)

rfgrasp_test(planner_conformance_test SOURCES planner_conformance_test.cpp
             LIBS rfgrasp::plugin_conformance)
rfgrasp_test(planner_behaviour_test SOURCES planner_behaviour_test.cpp
             LIBS rfgrasp::plugin_loader)
foreach(test_target planner_conformance_test planner_behaviour_test)
  if(TARGET ${test_target})
    add_dependencies(${test_target} ${rfgrasp_planner_plugins})
    target_compile_definitions(${test_target} PRIVATE
      RFGRASP_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
  endif()
endforeach()
