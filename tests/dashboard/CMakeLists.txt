# The dashboard in headless Chromium (Debian's chromium; CI installs it) against a live rfgraspd
# on the simulated cell, driven over the DevTools protocol by a stdlib-only Python script. Fails,
# never skips, when chromium is missing. Screenshots of each state: dashboard-artifacts/ here.
# Select it with `ctest -R dashboard` or `ctest -L browser`.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
if(RFGRASP_BUILD_TESTS AND TARGET rfgraspd)
  add_test(NAME dashboard_browser
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py
                   --daemon $<TARGET_FILE:rfgraspd> --source ${RFGRASP_SOURCE_DIR}
                   --dashboard ${RFGRASP_SOURCE_DIR}/dashboard
                   --artifacts ${CMAKE_BINARY_DIR}/tests/dashboard-artifacts)
  set_tests_properties(dashboard_browser PROPERTIES TIMEOUT 600 LABELS "browser;dashboard")
endif()
