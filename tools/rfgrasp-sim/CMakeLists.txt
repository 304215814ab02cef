# rfgrasp-sim: renders a scenario (color.png, depth.png, topdown.png, timing.json) and prints
# generated scenarios. main.cpp only parses the command line.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(rfgrasp-sim main.cpp render_command.cpp generate_command.cpp)
target_link_libraries(rfgrasp-sim PRIVATE rfgrasp::sim_render rfgrasp::sim_scene rfgrasp::robot CLI11::CLI11
                                          nlohmann_json::nlohmann_json ${OpenCV_LIBS} rfgrasp_build_flags)
target_include_directories(rfgrasp-sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rfgrasp-sim PRIVATE RFGRASP_SOURCE_DIR="${RFGRASP_SOURCE_DIR}")

if(RFGRASP_BUILD_TESTS)
  # Smoke tests: the tool renders a hand-written scenario and generates one of each kind.
  add_test(NAME rfgrasp_sim_render_smoke
           COMMAND rfgrasp-sim render --scenario ${RFGRASP_SOURCE_DIR}/configs/scenarios/in-box.yaml
                   --seed 3 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  foreach(kind occlusion cover two-boxes sort)
    add_test(NAME rfgrasp_sim_generate_${kind}
             COMMAND rfgrasp-sim generate --kind ${kind} --m 1 --seed 2
                     --out ${CMAKE_CURRENT_BINARY_DIR}/generated-${kind}.yaml)
  endforeach()
  add_test(NAME rfgrasp_sim_bad_scenario
           COMMAND rfgrasp-sim render --scenario ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt
                   --out ${CMAKE_CURRENT_BINARY_DIR}/bad)
  set_tests_properties(rfgrasp_sim_bad_scenario PROPERTIES WILL_FAIL TRUE)
endif()
