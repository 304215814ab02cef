# The simulated grasping cell that rfgrasp-train learns in and rfgrasp-bench's `grasp` command
# evaluates the grasp plugins in: a scene in the Bullet world, a rendered top-down view, and
# grasps executed by the arm the way the engine executes them.
add_library(rfgrasp_sim_grasp_cell sim_grasp_cell.cpp)
target_link_libraries(rfgrasp_sim_grasp_cell
  PUBLIC rfgrasp::sim_world rfgrasp::sim_render rfgrasp::sim_scene rfgrasp::robot rfgrasp::vision
         rfgrasp::plugin_sdk
  PRIVATE rfgrasp::common rfgrasp_build_flags)
add_library(rfgrasp::sim_grasp_cell ALIAS rfgrasp_sim_grasp_cell)
