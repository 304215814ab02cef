# RF perception: EPC/SGTIN decoding, class catalog, phase-based localizer, tracking and in-hand
# verification, inventory. Depends on Eigen and the hardware value types only; it never sees
# the simulator (its tests use sim/rf to generate reads).
find_package(yaml-cpp REQUIRED)
add_library(rfgrasp_rf epc.cpp catalog.cpp localizer.cpp locate.cpp tracking.cpp inventory.cpp)
target_link_libraries(rfgrasp_rf PUBLIC rfgrasp::hw PRIVATE yaml-cpp rfgrasp_build_flags)
add_library(rfgrasp::rf ALIAS rfgrasp_rf)

# The tests link the simulated channel (sim/rf), which is configured after this folder; the
# target is resolved at generate time.
rfgrasp_test(rf_test
             SOURCES test/epc_test.cpp test/catalog_test.cpp test/localizer_test.cpp test/locate_test.cpp
                     test/tracking_test.cpp test/inventory_test.cpp
             LIBS rfgrasp::rf rfgrasp_sim_rf)
