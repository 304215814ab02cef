# rfgraspd: the journal, the task service, the plugin host, the cell composition and main().
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)

add_library(rfgrasp_daemon_core journal.cpp task_service.cpp)
target_link_libraries(rfgrasp_daemon_core PUBLIC rfgrasp::api_codecs rfgrasp::api
                                          PRIVATE SQLite::SQLite3 spdlog::spdlog rfgrasp_build_flags)
add_library(rfgrasp::daemon_core ALIAS rfgrasp_daemon_core)

rfgrasp_test(daemon_test SOURCES test/journal_test.cpp test/task_service_test.cpp
             LIBS rfgrasp::daemon_core)
