# Loading plugins (dlopen from private copies, ABI checks) and hot-swappable plugin slots;
# shared by the daemon and the bench tool.
add_library(rfgrasp_plugin_loader plugin_library.cpp guarded_plugin.cpp)
target_link_libraries(rfgrasp_plugin_loader PUBLIC rfgrasp::plugin_sdk ${CMAKE_DL_LIBS}
                                            PRIVATE Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::plugin_loader ALIAS rfgrasp_plugin_loader)

# The test plugins it loads are built in plugins/testing.
rfgrasp_test(plugin_loader_test SOURCES test/plugin_loader_test.cpp test/guarded_plugin_test.cpp
             LIBS rfgrasp::plugin_loader)
if(TARGET plugin_loader_test)
  add_dependencies(plugin_loader_test test_planner_v1 test_planner_v2 test_planner_bad_selftest
                   test_plugin_wrong_abi)
  target_compile_definitions(plugin_loader_test PRIVATE
    RFGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
endif()
