# The LLRP RFID reader driver (Impinj Speedway/R700 with the Octane LLRP extensions), behind
# hw::RfReader. The codec (llrp_codec.cpp, llrp_decode.cpp) is pure and fuzzed; the connection and
# reader hold all the I/O. No vendor library. See README.md.
find_package(spdlog REQUIRED)

add_library(rfgrasp_drivers_llrp llrp_names.cpp llrp_codec.cpp llrp_decode.cpp
            llrp_connection.cpp llrp_reader.cpp llrp_setup.cpp)
target_link_libraries(rfgrasp_drivers_llrp
  PUBLIC rfgrasp::hw rfgrasp::common fmt::fmt
  PRIVATE spdlog::spdlog Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::drivers_llrp ALIAS rfgrasp_drivers_llrp)

# The codec on hand-built bytes, and the driver against a scripted fake reader in the test.
rfgrasp_test(drivers_llrp_test
  SOURCES test/llrp_codec_test.cpp test/llrp_reader_test.cpp test/fake_reader.cpp
          test/llrp_emulator_test.cpp
  LIBS rfgrasp::drivers_llrp rfgrasp::sim_llrp_emulator rfgrasp::hw_testing Threads::Threads
  TIMEOUT 60)
