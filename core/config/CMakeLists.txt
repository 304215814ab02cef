# Cell configuration (YAML -> validated structs) and the YAML reading helpers other loaders share.
find_package(yaml-cpp REQUIRED)
add_library(rfgrasp_config cell_config.cpp calibration_file.cpp device_config.cpp yaml_reader.cpp)
target_link_libraries(rfgrasp_config PUBLIC rfgrasp::hw yaml-cpp PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::config ALIAS rfgrasp_config)

rfgrasp_test(config_test SOURCES test/cell_config_test.cpp test/device_config_test.cpp test/calibration_file_test.cpp
             test/yaml_reader_test.cpp
             LIBS rfgrasp::config)
