# The Robotiq 2F-85 gripper over Modbus RTU or TCP (libmodbus), behind hw::Gripper. The register
# map and unit conversions (registers.cpp) are pure and fuzzed; gripper.cpp holds all the I/O.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(spdlog REQUIRED)

add_library(rfgrasp_drivers_robotiq registers.cpp gripper.cpp)
target_link_libraries(rfgrasp_drivers_robotiq
  PUBLIC rfgrasp::hw rfgrasp::common
  PRIVATE PkgConfig::LIBMODBUS spdlog::spdlog rfgrasp_build_flags)
add_library(rfgrasp::drivers_robotiq ALIAS rfgrasp_drivers_robotiq)

# The driver against the protocol emulator (sim/robotiq_emulator, a later folder: CMake resolves
# the names when it generates) over TCP and over a pseudo-terminal, one test on the sim cell.
rfgrasp_test(drivers_robotiq_test
  SOURCES test/registers_test.cpp test/gripper_test.cpp test/gripper_faults_test.cpp
  LIBS rfgrasp::drivers_robotiq rfgrasp::sim_robotiq_emulator rfgrasp::hw_testing
       rfgrasp::sim_drivers
  TIMEOUT 60)
