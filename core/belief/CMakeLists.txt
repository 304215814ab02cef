# Belief over the occluded regions (Eigen only): Gaussian regions, the sigmoid-gated observation
# model and EKF covariance update, the abstract clearance/occlusion queries, and WorldSnapshot,
# the planner plugins' input. core/mapping implements the queries and fills snapshots.
add_library(rfgrasp_belief observation_model.cpp world_snapshot.cpp)
target_link_libraries(rfgrasp_belief PUBLIC rfgrasp::hw PRIVATE rfgrasp_build_flags)
add_library(rfgrasp::belief ALIAS rfgrasp_belief)

rfgrasp_test(belief_test SOURCES test/observation_model_test.cpp test/world_snapshot_test.cpp
             LIBS rfgrasp::belief)
