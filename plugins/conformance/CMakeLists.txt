# The conformance suite every plugin of a kind must pass (GoogleTest, header-only): it loads the
# plugin through plugins/loader, as the daemon does. A target of its own, so that the SDK that
# plugins link stays free of the loader and of GoogleTest.
find_package(GTest REQUIRED)
add_library(rfgrasp_plugin_conformance INTERFACE)
target_link_libraries(rfgrasp_plugin_conformance INTERFACE rfgrasp::plugin_sdk
                                                           rfgrasp::plugin_loader GTest::gtest)
add_library(rfgrasp::plugin_conformance ALIAS rfgrasp_plugin_conformance)
