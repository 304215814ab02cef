# Simulated RF channel and reader (implements hw::RfReader): tags, occluders, table reflection,
# channel hopping, link budget and phase/RSSI noise; parameters loadable from YAML.
find_package(yaml-cpp REQUIRED)
add_library(rfgrasp_sim_rf channel_config.cpp rf_channel.cpp)
target_link_libraries(rfgrasp_sim_rf PUBLIC rfgrasp::hw rfgrasp::rf rfgrasp::sim_scene
                                     PRIVATE yaml-cpp rfgrasp_build_flags)
add_library(rfgrasp::sim_rf ALIAS rfgrasp_sim_rf)

rfgrasp_test(sim_rf_test SOURCES test/rf_channel_test.cpp test/channel_config_test.cpp
             LIBS rfgrasp::sim_rf)
