# The simulated cell behind the core/hw interfaces (the drivers the daemon uses with no hardware).
add_library(rfgrasp_sim_drivers sim_cell.cpp calibration_errors.cpp)
target_link_libraries(rfgrasp_sim_drivers
  PUBLIC rfgrasp::sim_world rfgrasp::sim_render rfgrasp::sim_rf rfgrasp::config rfgrasp::hw
  PRIVATE rfgrasp::rf rfgrasp_build_flags)
add_library(rfgrasp::sim_drivers ALIAS rfgrasp_sim_drivers)

rfgrasp_test(sim_drivers_test SOURCES test/sim_cell_test.cpp test/calibration_errors_test.cpp
             LIBS rfgrasp::sim_drivers)
