# A protocol emulator of the Robotiq 2F-85 (Modbus TCP and RTU on a pseudo-terminal) over any
# hw::Gripper, to test the real driver (drivers/robotiq) with. It shares no code with the driver
# and uses no Modbus library: the codec is written from the specification.
add_library(rfgrasp_sim_robotiq_emulator modbus_codec.cpp robotiq_model.cpp robotiq_emulator.cpp)
target_link_libraries(rfgrasp_sim_robotiq_emulator
  PUBLIC rfgrasp::hw Threads::Threads
  PRIVATE util rfgrasp_build_flags)
add_library(rfgrasp::sim_robotiq_emulator ALIAS rfgrasp_sim_robotiq_emulator)

rfgrasp_test(sim_robotiq_emulator_test
  SOURCES test/modbus_codec_test.cpp test/robotiq_emulator_test.cpp
  LIBS rfgrasp::sim_robotiq_emulator rfgrasp::hw_testing
  TIMEOUT 60)
