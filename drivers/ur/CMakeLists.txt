# The UR e-Series arm over its public interfaces: RTDE, the secondary interface and the
# dashboard server (no vendor library). See README.md.
add_library(rfgrasp_drivers_ur tcp_stream.cpp rtde_protocol.cpp rtde_client.cpp
            dashboard_client.cpp control_program.cpp ur_arm.cpp ur_arm_bringup.cpp)
find_package(spdlog REQUIRED)
target_link_libraries(rfgrasp_drivers_ur PUBLIC rfgrasp::hw fmt::fmt
                      PRIVATE spdlog::spdlog Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::drivers_ur ALIAS rfgrasp_drivers_ur)

# The driver against the controller emulator (test equipment: it shares no code with the driver).
rfgrasp_test(drivers_ur_test SOURCES test/rtde_protocol_test.cpp test/ur_arm_test.cpp
             LIBS rfgrasp::drivers_ur rfgrasp::sim_ur_emulator)

# RTDE receive jitter and setpoint round trip against the emulator, in real time (make bench).
if(RFGRASP_BUILD_BENCHMARKS)
  add_executable(rtde_bench bench/rtde_bench.cpp)
  target_link_libraries(rtde_bench PRIVATE rfgrasp::drivers_ur rfgrasp::sim_ur_emulator
                                           rfgrasp_build_flags)
  target_compile_definitions(rtde_bench PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")
endif()
