# Header-only: the error type and small utilities every rfgrasp library shares.
# g++ 12's libstdc++ has no <format>; fmt (Debian's libfmt-dev, also spdlog's) stands in.
find_package(fmt REQUIRED)
add_library(rfgrasp_common INTERFACE)
target_include_directories(rfgrasp_common INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_features(rfgrasp_common INTERFACE cxx_std_23)
target_link_libraries(rfgrasp_common INTERFACE fmt::fmt)
add_library(rfgrasp::common ALIAS rfgrasp_common)

rfgrasp_test(common_test SOURCES test/error_test.cpp LIBS rfgrasp::common)
