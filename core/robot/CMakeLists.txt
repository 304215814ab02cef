# RobotModel: URDF (urdfdom) chain, FK, Jacobian, analytic UR IK, limits, collision spheres.
find_package(urdfdom REQUIRED)
add_library(rfgrasp_robot robot_model.cpp ur_kinematics.cpp)
target_link_libraries(rfgrasp_robot PUBLIC rfgrasp::geometry
                                    PRIVATE ${urdfdom_LIBRARIES} rfgrasp_build_flags)
target_include_directories(rfgrasp_robot PRIVATE ${urdfdom_INCLUDE_DIRS})
add_library(rfgrasp::robot ALIAS rfgrasp_robot)

rfgrasp_test(robot_test SOURCES test/robot_model_test.cpp test/ur_ik_test.cpp
             LIBS rfgrasp::robot)
rfgrasp_benchmark(robot_bench SOURCES bench/robot_bench.cpp LIBS rfgrasp::robot)
