# The API contract (api/openapi.yaml) against a live rfgraspd: every operation to its success and
# its documented errors, every answer validated against the contract (python3-jsonschema).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
if(TARGET rfgraspd)
  add_test(NAME api_contract
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/contract_test.py
                   --daemon $<TARGET_FILE:rfgraspd> --source ${RFGRASP_SOURCE_DIR}
                   --plugin-dir ${CMAKE_BINARY_DIR}/plugins)
  set_tests_properties(api_contract PROPERTIES TIMEOUT 600)
endif()
