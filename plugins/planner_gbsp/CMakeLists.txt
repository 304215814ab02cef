# planner_gbsp: the paper's baseline planner plugin (GBSP without RF, colour-pixel switch rule);
# the optimisation is rfgrasp_gbsp_core from plugins/gbsp_core.
rfgrasp_add_plugin(planner_gbsp SOURCES gbsp_planner.cpp LIBS rfgrasp::gbsp_core)
