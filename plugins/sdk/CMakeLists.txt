# Header-only plugin SDK: the C entry point and descriptor, the Planner and GraspPolicy
# interfaces, and the conformance kit (testing/) every plugin of a kind must pass.
add_library(rfgrasp_plugin_sdk INTERFACE)
target_link_libraries(rfgrasp_plugin_sdk INTERFACE rfgrasp::belief rfgrasp::robot)
target_include_directories(rfgrasp_plugin_sdk INTERFACE ${PROJECT_SOURCE_DIR})
add_library(rfgrasp::plugin_sdk ALIAS rfgrasp_plugin_sdk)
