# rfgrasp_gbsp_core: the belief-space optimisation (Ipopt) shared by the planner_rf_gbsp plugin
# (RF-Grasp's RF-biased GBSP planner, paper §IV) and the planner_gbsp baseline; README.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Linked into plugin shared objects: compiled like them (hidden symbols, no STB_GNU_UNIQUE) so
# that dlclose still unloads the plugin. Ipopt's headers stay private to gbsp_solver.cpp.
add_library(rfgrasp_gbsp_core STATIC gbsp_core.cpp gbsp_solver.cpp)
target_link_libraries(rfgrasp_gbsp_core PUBLIC rfgrasp::plugin_sdk rfgrasp::config
                                        PRIVATE PkgConfig::IPOPT rfgrasp_build_flags)
target_compile_options(rfgrasp_gbsp_core PRIVATE -fvisibility=hidden
                                                 -fvisibility-inlines-hidden -fno-gnu-unique)
add_library(rfgrasp::gbsp_core ALIAS rfgrasp_gbsp_core)

rfgrasp_test(gbsp_core_test SOURCES test/gbsp_core_test.cpp LIBS rfgrasp::gbsp_core)

# Both planners on the same problems (loaded as plugins).
rfgrasp_benchmark(planner_bench SOURCES bench/planner_bench.cpp
                  LIBS rfgrasp::gbsp_core rfgrasp::plugin_loader)
if(TARGET planner_bench)
  add_dependencies(planner_bench planner_rf_gbsp planner_gbsp)
  target_compile_definitions(planner_bench PRIVATE RFGRASP_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
endif()
