# Small helpers so that each folder's CMakeLists.txt reads as a list of what it builds.

# rfgrasp_test(NAME SOURCES... LIBS...) adds a GoogleTest executable registered with ctest.
function(rfgrasp_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT RFGRASP_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                                        rfgrasp_build_flags)
  target_compile_definitions(${name} PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# rfgrasp_benchmark(NAME SOURCES... LIBS...) adds a Google Benchmark executable (not run by ctest).
function(rfgrasp_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT RFGRASP_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark rfgrasp_build_flags)
  target_compile_definitions(${name} PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")
endfunction()
