# rfgrasp-bench: one executable, one source file per subcommand (rf_bench.cpp: `rf`,
# mapping_bench_command.cpp: `mapping`, paper_bench.cpp: `paper`, grasp_bench.cpp: `grasp`).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# The paper's evaluation: trials through the daemon's composition (rfgrasp_daemon), the report.
add_library(rfgrasp_paper_bench paper_trial.cpp paper_report.cpp paper_bench.cpp ablation.cpp)
target_link_libraries(rfgrasp_paper_bench PUBLIC rfgrasp_daemon CLI11::CLI11
                                          nlohmann_json::nlohmann_json
                                          PRIVATE rfgrasp::dqn_core ${OpenCV_LIBS}
                                                  rfgrasp_build_flags)
target_include_directories(rfgrasp_paper_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rfgrasp_paper_bench PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")

add_executable(rfgrasp-bench main.cpp rf_bench.cpp mapping_bench_command.cpp grasp_bench.cpp)
target_compile_definitions(rfgrasp-bench PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")
# `grasp` runs the grasp plugins in the simulated grasping cell (sim/grasp_cell), through
# rfgrasp-train's evaluation (rfgrasp_train).
target_link_libraries(rfgrasp-bench PRIVATE rfgrasp::rf rfgrasp::sim_rf rfgrasp_mapping_bench rfgrasp::version
                                            rfgrasp_paper_bench rfgrasp_train
                                            rfgrasp::plugin_loader CLI11::CLI11
                                            nlohmann_json::nlohmann_json rfgrasp_build_flags)
# The paper and grasp benchmarks load the plugins at run time.
foreach(p planner_rf_gbsp grasp_rf_dqn planner_gbsp grasp_color_dqn)
  if(TARGET ${p})
    add_dependencies(rfgrasp-bench ${p})
  endif()
endforeach()

rfgrasp_test(paper_report_test SOURCES test/paper_report_test.cpp LIBS rfgrasp_paper_bench)
rfgrasp_test(ablation_test SOURCES test/ablation_test.cpp LIBS rfgrasp_paper_bench rfgrasp::dqn_core)
# The reduced run of the paper's evaluation (2-4 minutes on two cores, more under load).
rfgrasp_test(paper_smoke_test SOURCES test/paper_smoke_test.cpp LIBS nlohmann_json::nlohmann_json
             TIMEOUT 1500)
# Two grasp-only episodes per grasp plugin (well under a minute).
rfgrasp_test(grasp_bench_test SOURCES test/grasp_bench_test.cpp LIBS nlohmann_json::nlohmann_json)
# Both run the rfgrasp-bench executable the way a user does.
foreach(t paper_smoke_test grasp_bench_test)
  if(TARGET ${t})
    add_dependencies(${t} rfgrasp-bench)
    target_compile_definitions(${t} PRIVATE RFGRASP_BENCH_PATH="$<TARGET_FILE:rfgrasp-bench>"
                                            RFGRASP_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
  endif()
endforeach()
