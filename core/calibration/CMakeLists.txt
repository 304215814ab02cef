# Hand-eye calibration of the wrist camera from a ChArUco board (OpenCV aruco inside the .cpp
# files only; the headers use Eigen poses).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d aruco)
add_library(rfgrasp_calibration charuco_board.cpp board_detection.cpp hand_eye.cpp view_poses.cpp)
target_link_libraries(rfgrasp_calibration PUBLIC rfgrasp::hw rfgrasp::robot
                                          PRIVATE ${OpenCV_LIBS} rfgrasp_build_flags)
# SYSTEM: OpenCV 4.6's headers warn under C++23 (enum arithmetic).
target_include_directories(rfgrasp_calibration SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_library(rfgrasp::calibration ALIAS rfgrasp_calibration)

# The tests render the board with the simulated cell's renderer (sim/render, built after core/;
# a test may link it, the library never does).
rfgrasp_test(calibration_test
             SOURCES test/rendered_board.cpp test/charuco_board_test.cpp
                     test/board_detection_test.cpp test/hand_eye_test.cpp
                     test/view_poses_test.cpp
             LIBS rfgrasp::calibration rfgrasp::sim_render rfgrasp::robot)
