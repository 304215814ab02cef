# The world model: OctoMap occupancy over the workspace, occluded regions (PCL Euclidean
# clustering) fitted as Gaussians, frontiers, visibility around the tag, a dynamicEDT3D distance
# field, WorldSnapshot assembly, and the elevation memory of what the camera saw of the table.
# OctoMap/dynamicEDT3D stay in world_map.cpp, PCL in clustering.cpp; the public headers use
# Eigen and std types only.
find_package(octomap REQUIRED)
find_package(dynamicEDT3D REQUIRED)
# PCL's config also looks for VTK (for components we do not use), whose Debian config then
# needs MPI's C targets; keep VTK out of this directory's scope.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree segmentation)

add_library(rfgrasp_mapping world_map.cpp frozen_queries.cpp clustering.cpp world_snapshot.cpp
                            elevation_memory.cpp)
# rfgrasp_belief and rfgrasp_vision are configured after this folder; the targets are resolved
# at generate time.
target_link_libraries(rfgrasp_mapping PUBLIC rfgrasp_belief rfgrasp_vision rfgrasp::hw
                                      PRIVATE ${DYNAMICEDT3D_LIBRARIES} ${OCTOMAP_LIBRARIES}
                                              pcl_common pcl_search pcl_kdtree pcl_segmentation
                                              rfgrasp_build_flags)
target_include_directories(rfgrasp_mapping SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS}
                                                          ${DYNAMICEDT3D_INCLUDE_DIRS})
# PCL only in clustering.cpp, so that the other files compile without its include paths.
# (Only the four PCL libraries are linked; ${PCL_LIBRARIES} would drag in VTK.)
# /usr/include is dropped: as an explicit -I it breaks libstdc++'s #include_next <math.h>.
set(rfgrasp_pcl_include_dirs ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM rfgrasp_pcl_include_dirs /usr/include)
set_source_files_properties(clustering.cpp PROPERTIES INCLUDE_DIRECTORIES
                                                      "${rfgrasp_pcl_include_dirs}")
add_library(rfgrasp::mapping ALIAS rfgrasp_mapping)

# Analytic scenes with exact depth and ground truth, for the tests and the benchmark.
add_library(rfgrasp_mapping_testing testing/synthetic_scene.cpp)
target_link_libraries(rfgrasp_mapping_testing PUBLIC rfgrasp::hw PRIVATE rfgrasp_build_flags)

rfgrasp_test(mapping_test
             SOURCES test/world_map_test.cpp test/regions_test.cpp test/clearance_test.cpp
                     test/synthetic_scene_test.cpp
                     test/clustering_test.cpp test/elevation_memory_test.cpp
             LIBS rfgrasp::mapping rfgrasp_mapping_testing)

add_subdirectory(bench)
