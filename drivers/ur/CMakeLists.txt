# The UR e-Series arm over its public interfaces: RTDE, the secondary interface and the
# dashboard server (no vendor library). See README.md.
add_library(rfgrasp_drivers_ur tcp_stream.cpp rtde_protocol.cpp rtde_client.cpp
            dashboard_client.cpp control_program.cpp ur_arm.cpp ur_arm_bringup.cpp)
find_package(spdlog REQUIRED)
target_link_libraries(rfgrasp_drivers_ur PUBLIC rfgrasp::hw fmt::fmt
                      PRIVATE spdlog::spdlog Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::drivers_ur ALIAS rfgrasp_drivers_ur)

rfgrasp_test(drivers_ur_test SOURCES test/rtde_protocol_test.cpp LIBS rfgrasp::drivers_ur)
