# libFuzzer targets, built by `make fuzz` (RFGRASP_FUZZ=ON, clang): the parsers of what the
# daemon is sent. Seed corpora live in corpus/<target>/; `make fuzz FUZZ_S=N` runs each N s.
set(_fuzz_targets
    http_request=rfgrasp::api
    codecs=rfgrasp::api_codecs
    cell_config=rfgrasp::config
    scenario_yaml=rfgrasp::sim_scene
    epc=rfgrasp::rf
    event_id_query=rfgrasp::api
    rtde=rfgrasp::drivers_ur
    robotiq_status=rfgrasp::drivers_robotiq
    llrp=rfgrasp::drivers_llrp)
foreach(entry IN LISTS _fuzz_targets)
  string(REPLACE "=" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${RFGRASP_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${lib} rfgrasp_build_flags)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
