# Clients of rfgraspd: a blocking HTTP/SSE client library, rfgraspctl, and (python/) a
# stdlib-only Python client.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(rfgrasp_http_client http_client.cpp)
target_link_libraries(rfgrasp_http_client PUBLIC rfgrasp::common
                                          PRIVATE Boost::system Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::http_client ALIAS rfgrasp_http_client)

add_executable(rfgraspctl rfgraspctl/main.cpp)
target_link_libraries(rfgraspctl PRIVATE rfgrasp::http_client CLI11::CLI11
                                         nlohmann_json::nlohmann_json rfgrasp_build_flags)
