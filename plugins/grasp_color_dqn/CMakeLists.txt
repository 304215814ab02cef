# The colour-attention baseline grasping policy; the network code is grasp_rf_dqn's dqn_core.
rfgrasp_add_plugin(grasp_color_dqn SOURCES grasp_color_dqn.cpp LIBS rfgrasp::dqn_core)
