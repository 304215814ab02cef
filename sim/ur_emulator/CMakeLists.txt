# A protocol emulator of a UR e-Series controller (RTDE, primary/secondary, dashboard, URScript)
# backed by the simulated cell: the test bench of drivers/ur. It shares no code with the driver.
add_library(rfgrasp_sim_ur_emulator
  ur_types.cpp
  urscript_value.cpp urscript_lexer.cpp urscript_parser.cpp urscript_expressions.cpp
  urscript_builtins.cpp
  urscript_interpreter.cpp
  controller.cpp controller_program.cpp
  socket_server.cpp rtde_fields.cpp rtde_server.cpp dashboard_server.cpp primary_server.cpp
  ur_emulator.cpp)
target_link_libraries(rfgrasp_sim_ur_emulator
  PUBLIC rfgrasp::sim_drivers rfgrasp::robot Threads::Threads
  PRIVATE fmt::fmt rfgrasp_build_flags)
add_library(rfgrasp::sim_ur_emulator ALIAS rfgrasp_sim_ur_emulator)

rfgrasp_test(sim_ur_emulator_test
             SOURCES test/urscript_test.cpp test/test_support.cpp test/rtde_test.cpp
                     test/dashboard_test.cpp test/control_test.cpp
             LIBS rfgrasp::sim_ur_emulator TIMEOUT 120)
