# Hardware interfaces only (Arm, Gripper, Camera, RfReader), trajectory checks, and test doubles.
# Real drivers and the simulated cell implement these elsewhere.
add_library(rfgrasp_hw trajectory.cpp)
target_link_libraries(rfgrasp_hw PUBLIC rfgrasp::geometry PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::hw ALIAS rfgrasp_hw)

# Scripted doubles for tests of the layers above (engine, daemon).
add_library(rfgrasp_hw_testing testing/fakes.cpp)
target_link_libraries(rfgrasp_hw_testing PUBLIC rfgrasp::hw PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::hw_testing ALIAS rfgrasp_hw_testing)

rfgrasp_test(hw_test SOURCES test/trajectory_test.cpp test/fakes_test.cpp
             LIBS rfgrasp::hw_testing)
