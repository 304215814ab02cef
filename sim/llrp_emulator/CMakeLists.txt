# An LLRP 1.0.1 reader emulator (Impinj-class) over any hw::RfReader, to test the real LLRP
# driver (drivers/llrp) with. It shares no code with the driver and uses no LLRP library: the
# codec is written from the specification.
add_library(rfgrasp_sim_llrp_emulator llrp_wire.cpp llrp_messages.cpp llrp_specs.cpp
                                      llrp_reader_model.cpp llrp_emulator.cpp)
target_link_libraries(rfgrasp_sim_llrp_emulator
  PUBLIC rfgrasp::hw Threads::Threads
  PRIVATE fmt::fmt rfgrasp_build_flags)
add_library(rfgrasp::sim_llrp_emulator ALIAS rfgrasp_sim_llrp_emulator)

rfgrasp_test(sim_llrp_emulator_test
  SOURCES test/llrp_test_client.cpp test/llrp_emulator_test.cpp test/llrp_fault_test.cpp
  LIBS rfgrasp::sim_llrp_emulator rfgrasp::hw_testing rfgrasp::sim_drivers fmt::fmt
  TIMEOUT 60)
