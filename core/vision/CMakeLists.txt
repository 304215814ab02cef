# Vision on RGB-D frames (Eigen only): orthographic colour and depth heightmaps of the table and
# the attention maps the grasp policies use (RF binary mask and kernel, colour attention).
add_library(rfgrasp_vision projection.cpp attention.cpp color_match.cpp)
target_link_libraries(rfgrasp_vision PUBLIC rfgrasp::hw PRIVATE rfgrasp::common rfgrasp_build_flags)
add_library(rfgrasp::vision ALIAS rfgrasp_vision)

rfgrasp_test(vision_test SOURCES test/projection_test.cpp test/attention_test.cpp
                         test/color_match_test.cpp
             LIBS rfgrasp::vision)
