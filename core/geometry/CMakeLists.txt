# Poses and frames (Eigen): header-light helpers shared by every library.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(rfgrasp_geometry pose.cpp top_down.cpp)
target_link_libraries(rfgrasp_geometry PUBLIC rfgrasp::common Eigen3::Eigen
                                       PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::geometry ALIAS rfgrasp_geometry)

rfgrasp_test(geometry_test SOURCES test/pose_test.cpp LIBS rfgrasp::geometry)
