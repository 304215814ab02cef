# The mapping benchmark as a library (for tools/rfgrasp-bench) and a small executable.
add_library(rfgrasp_mapping_bench mapping_bench.cpp)
target_link_libraries(rfgrasp_mapping_bench PUBLIC rfgrasp::mapping
                                            PRIVATE rfgrasp_mapping_testing ${OCTOMAP_LIBRARIES}
                                                    rfgrasp_build_flags)
target_include_directories(rfgrasp_mapping_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

add_executable(rfgrasp-mapping-bench main.cpp)
target_link_libraries(rfgrasp-mapping-bench PRIVATE rfgrasp_mapping_bench rfgrasp_build_flags)
