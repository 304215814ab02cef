# Integration and end-to-end tests, plugin conformance, fuzz targets.
add_subdirectory(plugins)
add_subdirectory(e2e)
add_subdirectory(dds)
add_subdirectory(contract)
