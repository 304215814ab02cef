# End to end over DDS: start rfgraspd with DDS on (loopback, a domain of the test's own) and
# follow an inventory task on the DDS topics from another process, as a dashboard would.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(nlohmann_json REQUIRED)
rfgrasp_test(daemon_dds_e2e_test SOURCES daemon_dds_e2e_test.cpp
             LIBS rfgrasp::api_dds rfgrasp::robot rfgrasp::http_client Boost::system
                  nlohmann_json::nlohmann_json)
if(TARGET daemon_dds_e2e_test)
  add_dependencies(daemon_dds_e2e_test rfgraspd)
  target_compile_definitions(daemon_dds_e2e_test PRIVATE RFGRASPD_PATH="$<TARGET_FILE:rfgraspd>")
endif()
