# The paper's RF-attention grasping policy (§V) as a plugin; its weights ship in weights/.
rfgrasp_add_plugin(grasp_rf_dqn SOURCES grasp_rf_dqn.cpp LIBS rfgrasp::dqn_core)

rfgrasp_test(grasp_rf_dqn_test SOURCES test/grasp_rf_dqn_test.cpp
             LIBS rfgrasp::plugin_loader rfgrasp::dqn_core)
if(TARGET grasp_rf_dqn_test)
  add_dependencies(grasp_rf_dqn_test grasp_rf_dqn grasp_color_dqn)
  target_compile_definitions(grasp_rf_dqn_test PRIVATE
    RFGRASP_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
    RFGRASP_WEIGHTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/weights")
endif()

rfgrasp_benchmark(grasp_decide_bench SOURCES bench/decide_bench.cpp LIBS rfgrasp::dqn_core)
if(TARGET grasp_decide_bench)
  target_compile_definitions(grasp_decide_bench PRIVATE
    RFGRASP_WEIGHTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/weights")
endif()
