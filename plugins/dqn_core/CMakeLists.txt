# The DQN grasping core shared by grasp_rf_dqn, grasp_color_dqn and rfgrasp-train: the Q-network
# (libtorch, confined to q_network.cpp) and the policy around it (attention, crop, decision).
# gripper_clearance.cpp checks grasp candidates against the heightmap with OpenCV,
# container_check.cpp drops those on the walls of what holds the target, arm_clearance.cpp checks
# the arm's links along the way down.
find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(rfgrasp_dqn_core STATIC q_network.cpp dqn_policy.cpp gripper_clearance.cpp
                                    container_check.cpp arm_clearance.cpp)
target_link_libraries(rfgrasp_dqn_core PUBLIC rfgrasp::vision rfgrasp::plugin_sdk rfgrasp::common
                                       PRIVATE rfgrasp::config ${TORCH_LIBRARIES} ${OpenCV_LIBS}
                                               rfgrasp_build_flags)
target_include_directories(rfgrasp_dqn_core SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Torch's headers warn under -Wshadow/-Wpedantic; they are not ours to fix.
target_include_directories(rfgrasp_dqn_core SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
set_source_files_properties(q_network.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-shadow;-Wno-pedantic;-Wno-unused-parameter")
add_library(rfgrasp::dqn_core ALIAS rfgrasp_dqn_core)

rfgrasp_test(dqn_core_test SOURCES test/q_network_test.cpp test/dqn_policy_test.cpp
             test/gripper_clearance_test.cpp test/container_check_test.cpp
             test/arm_clearance_test.cpp
             LIBS rfgrasp::dqn_core)
if(TARGET dqn_core_test)
  # q_network_test writes a weights file of the wrong shape with libtorch itself.
  target_include_directories(dqn_core_test SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(dqn_core_test PRIVATE ${TORCH_LIBRARIES})
  target_compile_options(dqn_core_test PRIVATE -Wno-shadow -Wno-pedantic -Wno-unused-parameter)
endif()
