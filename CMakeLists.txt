cmake_minimum_required(VERSION 3.25)
project(rfgrasp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Core libraries are static and linked into plugin shared objects too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RFGRASP_WERROR "Treat compiler warnings as errors" OFF)
option(RFGRASP_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RFGRASP_TSAN "Build with ThreadSanitizer" OFF)
option(RFGRASP_BUILD_TESTS "Build unit and integration tests" ON)
option(RFGRASP_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
# A build of the fuzz targets alone (fuzz/): clang with libFuzzer, ASan and UBSan, and only the
# light libraries whose parsers they exercise. `make fuzz` configures it in its own folder.
option(RFGRASP_FUZZ "Build the libFuzzer targets only (clang)" OFF)
if(RFGRASP_FUZZ)
  set(RFGRASP_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(RFGRASP_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RfgraspOptions)
include(RfgraspTargets)
include(RfgraspInstallDirs)

# Dependencies many folders use; found once here so their imported targets are visible everywhere.
find_package(fmt REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

if(RFGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(RFGRASP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE RFGRASP_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RFGRASP_GIT_COMMIT)
  set(RFGRASP_GIT_COMMIT "nogit")
endif()

# Where the repository's data lives, for tools and tests that load configs.
set(RFGRASP_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# One library per folder, listed in dependency order. A folder joins the build once it has a
# CMakeLists.txt, so work on a new library can land folder by folder.
set(RFGRASP_FOLDERS
    core/common core/geometry core/robot core/hw core/config core/rf core/mapping core/belief
    core/vision core/calibration core/engine
    drivers/ur drivers/robotiq drivers/llrp drivers/ros_msgs drivers/ros_camera
    sim/rf sim/scene sim/render sim/world sim/drivers sim/grasp_cell sim/ur_emulator
    sim/robotiq_emulator sim/llrp_emulator sim/ros_camera_emulator
    plugins/sdk plugins/loader plugins/conformance plugins/testing plugins/gbsp_core plugins/planner_rf_gbsp
    plugins/planner_gbsp plugins/dqn_core plugins/grasp_rf_dqn plugins/grasp_color_dqn
    api api/dds daemon clients
    tools/rfgrasp-robot tools/rfgrasp-sim tools/rfgrasp-bench tools/rfgrasp-train
    tools/rfgrasp-calibrate
    tests)
if(RFGRASP_FUZZ)
  set(RFGRASP_FOLDERS core/common core/geometry core/hw core/config core/rf core/engine sim/scene
                      drivers/ur drivers/robotiq drivers/llrp api fuzz)
endif()
foreach(folder IN LISTS RFGRASP_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

# What `cmake --install` lays out and the .deb CPack makes of it.
include(RfgraspPackaging)
