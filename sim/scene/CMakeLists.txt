# Scene description of the simulated cell: primitives, occluders, covers, bins; YAML scenario
# files; the seeded generator for the paper's settings.
find_package(yaml-cpp REQUIRED)
add_library(rfgrasp_sim_scene scene.cpp scenario_yaml.cpp generator.cpp visibility.cpp
                              nominal_camera.cpp)
target_link_libraries(rfgrasp_sim_scene PUBLIC rfgrasp::geometry rfgrasp::hw
                                        PRIVATE yaml-cpp rfgrasp_build_flags)
add_library(rfgrasp::sim_scene ALIAS rfgrasp_sim_scene)

set(_sim_scene_test_libs rfgrasp::sim_scene)
set(_sim_scene_test_defs "")
if(TARGET rfgrasp_robot)
  # Cross-check the generator's nominal camera model against the URDF.
  list(APPEND _sim_scene_test_libs rfgrasp::robot)
  set(_sim_scene_test_defs RFGRASP_HAVE_ROBOT_MODEL=1)
endif()
rfgrasp_test(sim_scene_test
             SOURCES test/scene_test.cpp test/scenario_yaml_test.cpp test/generator_test.cpp
             LIBS ${_sim_scene_test_libs})
if(TARGET sim_scene_test AND _sim_scene_test_defs)
  target_compile_definitions(sim_scene_test PRIVATE ${_sim_scene_test_defs})
endif()
