# rfgrasp-bench: one executable, one source file per subcommand (rf_bench.cpp: `rf`).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(rfgrasp-bench main.cpp rf_bench.cpp)
target_link_libraries(rfgrasp-bench PRIVATE rfgrasp::rf rfgrasp::sim_rf CLI11::CLI11
                                            nlohmann_json::nlohmann_json rfgrasp_build_flags)
