# Mechanical search: task types (shared with the daemon and the API) and the engine that runs
# localize -> servo -> grasp -> verify -> place on the core/hw interfaces.
add_library(rfgrasp_engine_types task.cpp)
target_link_libraries(rfgrasp_engine_types PUBLIC rfgrasp::geometry PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::engine_types ALIAS rfgrasp_engine_types)

rfgrasp_test(engine_types_test SOURCES test/task_test.cpp LIBS rfgrasp::engine_types)

if(RFGRASP_FUZZ)
  return()  # the fuzz build needs the task types only
endif()

add_library(rfgrasp_engine mechanical_search.cpp sensing.cpp motion.cpp explore.cpp
            grasp_decision.cpp grasp_execution.cpp verify.cpp carry.cpp place.cpp arm_sweep.cpp
            crossing.cpp place_goal.cpp engine_config.cpp)
target_link_libraries(rfgrasp_engine
  PUBLIC rfgrasp::engine_types rfgrasp::hw rfgrasp::robot rfgrasp::rf rfgrasp::mapping
         rfgrasp::vision rfgrasp::plugin_sdk rfgrasp::config
  PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::engine ALIAS rfgrasp_engine)

rfgrasp_test(engine_test SOURCES test/arm_sweep_test.cpp test/crossing_test.cpp test/place_goal_test.cpp
                             test/engine_config_test.cpp
             LIBS rfgrasp::engine)

# The engine in-process on the simulated cell with the scripted plugins (seconds, no daemon).
rfgrasp_test(engine_search_test SOURCES test/engine_fixture.cpp test/mechanical_search_test.cpp
                                    test/color_baseline_test.cpp
             LIBS rfgrasp::engine rfgrasp::sim_drivers rfgrasp::sim_scene rfgrasp::plugin_testing)

