# RGB-D rendering of the simulated cell by ray casting (Embree 3, threads through TBB).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
add_library(rfgrasp_sim_render renderer.cpp depth_artifacts.cpp charuco_print.cpp)
target_link_libraries(rfgrasp_sim_render PUBLIC rfgrasp::sim_scene rfgrasp::calibration
                                         PRIVATE embree TBB::tbb rfgrasp_build_flags)
add_library(rfgrasp::sim_render ALIAS rfgrasp_sim_render)

set(_sim_render_test_libs rfgrasp::sim_render)
if(TARGET rfgrasp_robot)
  list(APPEND _sim_render_test_libs rfgrasp::robot)
endif()
rfgrasp_test(sim_render_test SOURCES test/renderer_test.cpp test/occlusion_test.cpp
                                     test/depth_artifacts_test.cpp
             LIBS ${_sim_render_test_libs})
if(TARGET sim_render_test AND TARGET rfgrasp_robot)
  target_compile_definitions(sim_render_test PRIVATE RFGRASP_HAVE_ROBOT_MODEL=1)
endif()
rfgrasp_benchmark(sim_render_bench SOURCES bench/render_bench.cpp LIBS rfgrasp::sim_render)
