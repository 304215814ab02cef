# planner_rf_gbsp: RF-Grasp's RF-biased GBSP planner plugin (paper §IV), on rfgrasp_gbsp_core
# (plugins/gbsp_core, shared with the planner_gbsp baseline).
rfgrasp_add_plugin(planner_rf_gbsp SOURCES rf_gbsp_planner.cpp LIBS rfgrasp::gbsp_core)
