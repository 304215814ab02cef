# What `cmake --install` lays out (cmake/RfgraspInstallDirs.cmake has the folders), and the
# Debian packages CPack makes of it (`make package`): rfgrasp (component runtime: the binaries,
# plugins, data, the cell config, the systemd unit, the rfgrasp user) and rfgrasp-dev
# (component sdk: the plugin SDK, cmake/RfgraspSdk.cmake).
if(RFGRASP_FUZZ)
  return()
endif()

set(RFGRASP_FULL_SHAREDIR ${CMAKE_INSTALL_PREFIX}/${RFGRASP_INSTALL_SHAREDIR})
set(RFGRASP_FULL_SYSCONFDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/rfgrasp)
set(RFGRASP_FULL_STATEDIR ${CMAKE_INSTALL_FULL_LOCALSTATEDIR}/lib/rfgrasp)
set(RFGRASP_DEFAULTS_FILE ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default/rfgraspd)
_rfgrasp_dest(_defaults_dest ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default)
set(_systemd_dest lib/systemd/system)
set(_sysusers_dest lib/sysusers.d)
set(RFGRASP_SYSUSERS_FILE ${CMAKE_INSTALL_PREFIX}/${_sysusers_dest}/rfgrasp.conf)

# Binaries: the daemon and what operators run beside it, then the evaluation tools.
foreach(bin rfgraspd rfgraspctl rfgrasp-calibrate rfgrasp-robot rfgrasp-sim rfgrasp-bench
            rfgrasp-train)
  if(TARGET ${bin})
    install(TARGETS ${bin} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  endif()
endforeach()
# The plugins the cells load (the test plugins stay in the build).
foreach(plugin planner_rf_gbsp planner_gbsp grasp_rf_dqn grasp_color_dqn)
  if(TARGET ${plugin})
    install(TARGETS ${plugin} LIBRARY DESTINATION ${RFGRASP_INSTALL_PLUGINDIR} COMPONENT runtime)
  endif()
endforeach()

# Data: the robot, the scenarios and example cells as configs/ has them (their relative paths
# keep working), the trained weights, the API contract, the dashboard and the README.
set(_src ${PROJECT_SOURCE_DIR})
install(DIRECTORY ${_src}/configs/robots ${_src}/configs/scenarios ${_src}/configs/cells
        DESTINATION ${RFGRASP_INSTALL_SHAREDIR} COMPONENT runtime)
install(FILES ${_src}/configs/auth.example.yaml ${_src}/api/openapi.yaml ${_src}/README.md
        DESTINATION ${RFGRASP_INSTALL_SHAREDIR} COMPONENT runtime)
# The web dashboard rfgraspd serves at / (its static files; README.md stays in the source).
install(DIRECTORY ${_src}/dashboard/ DESTINATION ${RFGRASP_INSTALL_SHAREDIR}/dashboard
        COMPONENT runtime FILES_MATCHING PATTERN "*.html" PATTERN "*.js" PATTERN "*.css"
        PATTERN "*.svg")
install(DIRECTORY ${_src}/plugins/grasp_rf_dqn/weights/ DESTINATION ${RFGRASP_INSTALL_SHAREDIR}/weights
        COMPONENT runtime FILES_MATCHING PATTERN "*.pt" PATTERN "README.md")

# The cell the daemon runs by default: the simulated one, whose robot, plugins and weights are
# left to the installed layout's defaults.
install(FILES ${_src}/configs/cells/sim-default.yaml DESTINATION ${RFGRASP_INSTALL_SYSCONFDIR}
        RENAME cell.yaml COMPONENT runtime)
install(FILES ${_src}/deploy/rfgraspd.default DESTINATION ${_defaults_dest} RENAME rfgraspd
        COMPONENT runtime)
install(DIRECTORY DESTINATION ${RFGRASP_INSTALL_STATEDIR} COMPONENT runtime)

# systemd: the unit and the rfgrasp user.
configure_file(${_src}/deploy/rfgraspd.service.in ${CMAKE_BINARY_DIR}/deploy/rfgraspd.service @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/deploy/rfgraspd.service DESTINATION ${_systemd_dest}
        COMPONENT runtime)
install(FILES ${_src}/deploy/rfgrasp.sysusers DESTINATION ${_sysusers_dest} RENAME rfgrasp.conf
        COMPONENT runtime)

# The plugin SDK (component sdk).
include(RfgraspSdk)

# The Debian packages. cpack installs what is built and builds nothing (`make package` builds
# first): a package made beside running tests never relinks the binaries under them.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rfgrasp)
set(CPACK_PACKAGE_VENDOR "rfgrasp")
set(CPACK_PACKAGE_CONTACT "rfgrasp maintainers <maintainers@rfgrasp.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "RF-visual mechanical search: the rfgrasp cell daemon")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime sdk)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Depends: from the shared libraries the binaries and plugins link (dpkg-shlibdeps).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME rfgrasp)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "systemd, curl")
set(CPACK_DEBIAN_SDK_PACKAGE_NAME rfgrasp-dev)
set(CPACK_DEBIAN_SDK_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_SDK_PACKAGE_DEPENDS
    "cmake (>= 3.25), g++ (>= 4:12), libeigen3-dev, libfmt-dev, liburdfdom-dev")
set(CPACK_DEBIAN_SDK_DESCRIPTION "rfgrasp plugin SDK: headers and CMake package (rfgrasp_sdk)")

set(_deb ${CMAKE_BINARY_DIR}/deploy/debian)
foreach(script postinst prerm postrm)
  configure_file(${_src}/deploy/debian/${script}.in ${_deb}/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                  WORLD_READ WORLD_EXECUTE)
endforeach()
# conffiles: dpkg keeps an operator's edits to these across upgrades.
file(WRITE ${_deb}/conffiles "${RFGRASP_FULL_SYSCONFDIR}/cell.yaml\n${RFGRASP_DEFAULTS_FILE}\n")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${_deb}/postinst ${_deb}/prerm ${_deb}/postrm ${_deb}/conffiles)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
