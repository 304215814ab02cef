# rfgraspd: the journal, the task service, the plugin host, the cell composition and main().
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)

find_package(prometheus-cpp REQUIRED)
add_library(rfgrasp_daemon_core journal.cpp task_service.cpp task_service_cell.cpp data_dir_lock.cpp
                                metrics.cpp)
target_link_libraries(rfgrasp_daemon_core PUBLIC rfgrasp::api_codecs rfgrasp::api
                                          PRIVATE SQLite::SQLite3 spdlog::spdlog prometheus-cpp::core
                                                  rfgrasp_build_flags)
add_library(rfgrasp::daemon_core ALIAS rfgrasp_daemon_core)

find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# The DDS relay (api/dds behind it): its own small library so its test needs no cell.
add_library(rfgrasp_daemon_dds dds_bridge.cpp robot_state_topics.cpp scene_markers.cpp)
target_link_libraries(rfgrasp_daemon_dds PUBLIC rfgrasp::api rfgrasp::api_dds rfgrasp::config
                                                rfgrasp::robot
                                         PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json
                                                 rfgrasp_build_flags)

# The camera decorator that keeps the newest frame for GET /v1/camera/latest.jpg (OpenCV's
# JPEG encoder inside latest_frame.cpp only).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(rfgrasp_daemon_frames latest_frame.cpp)
target_link_libraries(rfgrasp_daemon_frames
  PUBLIC rfgrasp::hw
  PRIVATE ${OpenCV_LIBS} spdlog::spdlog rfgrasp_build_flags)
# SYSTEM: OpenCV 4.6's headers warn under C++23 (enum arithmetic).
target_include_directories(rfgrasp_daemon_frames SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_library(rfgrasp_daemon plugin_host.cpp cell.cpp devices.cpp daemon.cpp log_format.cpp)
target_link_libraries(rfgrasp_daemon
  PUBLIC rfgrasp::daemon_core rfgrasp_daemon_frames
         rfgrasp::engine rfgrasp::plugin_loader rfgrasp::sim_drivers
         rfgrasp::drivers_ur rfgrasp::drivers_robotiq rfgrasp::drivers_ros_camera
         rfgrasp::drivers_llrp rfgrasp::sim_ur_emulator rfgrasp::sim_robotiq_emulator
         rfgrasp::sim_ros_camera_emulator rfgrasp::sim_llrp_emulator
  PRIVATE rfgrasp::api rfgrasp::version rfgrasp_daemon_dds PkgConfig::SYSTEMD spdlog::spdlog rfgrasp_build_flags)

add_executable(rfgraspd main.cpp)
target_link_libraries(rfgraspd PRIVATE rfgrasp_daemon rfgrasp::version CLI11::CLI11 rfgrasp_build_flags)
target_compile_definitions(rfgraspd PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")
# The plugins the default cell loads are built with the daemon.
foreach(p planner_rf_gbsp grasp_rf_dqn planner_gbsp grasp_color_dqn)
  if(TARGET ${p})
    add_dependencies(rfgraspd ${p})
  endif()
endforeach()

rfgrasp_test(daemon_test SOURCES test/journal_test.cpp test/task_service_test.cpp
                                 test/task_service_hardening_test.cpp test/data_dir_lock_test.cpp
                                 test/metrics_test.cpp
             LIBS rfgrasp::daemon_core)
rfgrasp_test(daemon_dds_test SOURCES test/dds_bridge_test.cpp test/scene_markers_test.cpp
             LIBS rfgrasp_daemon_dds rfgrasp::daemon_core)
rfgrasp_test(daemon_frames_test SOURCES test/latest_frame_test.cpp
             LIBS rfgrasp_daemon_frames rfgrasp::api rfgrasp::hw_testing ${OpenCV_LIBS})
if(TARGET daemon_frames_test)
  target_include_directories(daemon_frames_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
