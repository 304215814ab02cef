# The wire: JSON codecs, auth, REST routing (transport-free) and the Beast HTTP/SSE server.
# openapi.yaml is the contract; the server also serves it at /v1/openapi.yaml.
find_package(nlohmann_json REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)

add_library(rfgrasp_api_codecs codecs.cpp event_codecs.cpp)
target_link_libraries(rfgrasp_api_codecs PUBLIC rfgrasp::engine_types nlohmann_json::nlohmann_json
                                         PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::api_codecs ALIAS rfgrasp_api_codecs)

file(READ ${CMAKE_CURRENT_SOURCE_DIR}/openapi.yaml RFGRASP_OPENAPI_TEXT)
configure_file(openapi_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS openapi.yaml)

add_library(rfgrasp_api router.cpp request_guard.cpp auth.cpp http_server.cpp http_wire.cpp
                        static_assets.cpp
                        ${CMAKE_CURRENT_BINARY_DIR}/openapi_text.cpp)
target_link_libraries(rfgrasp_api PUBLIC rfgrasp::api_codecs rfgrasp::config
                                  PRIVATE Boost::system Threads::Threads spdlog::spdlog
                                          rfgrasp_build_flags)
add_library(rfgrasp::api ALIAS rfgrasp_api)

rfgrasp_test(api_test SOURCES test/codecs_test.cpp test/router_test.cpp test/auth_test.cpp
                              test/request_guard_test.cpp test/event_schema_test.cpp
                              test/static_assets_test.cpp
             LIBS rfgrasp::api yaml-cpp)
