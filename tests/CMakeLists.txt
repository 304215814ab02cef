# Integration and end-to-end tests, plugin conformance, the API contract, the install, the
# dashboard in a browser.
add_subdirectory(plugins)
add_subdirectory(e2e)
add_subdirectory(dds)
add_subdirectory(contract)
add_subdirectory(install)
add_subdirectory(dashboard)
