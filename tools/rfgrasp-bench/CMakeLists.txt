# rfgrasp-bench: one executable, one source file per subcommand (rf_bench.cpp: `rf`,
# mapping_bench_command.cpp: `mapping`).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(rfgrasp-bench main.cpp rf_bench.cpp mapping_bench_command.cpp)
target_link_libraries(rfgrasp-bench PRIVATE rfgrasp::rf rfgrasp::sim_rf rfgrasp_mapping_bench CLI11::CLI11
                                            nlohmann_json::nlohmann_json rfgrasp_build_flags)
