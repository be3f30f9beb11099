# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Install rules and package files (included at the end of the top-level
# CMakeLists.txt). Two install components:
#   rt    libsarrt.a, rt/include/sarrt/*, sarrtConfig.cmake + version file
#         (imported target sarrt::rt), sarrt.pc, LICENSE / CITATION.cff
#   host  the host tools (sar-precompute, sar-map, sar-fit, sar-hil, sar-node,
#         sar-experiment) when SARRT_HOST_TOOLS is on
#   cmake --install build/release --prefix /opt/sarrt --component rt
# sarrt::rt depends on no Eigen, GDAL, SuiteSparse or any host library: rt
# links nothing but libm.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SARRT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sarrt)
set_target_properties(sarrt PROPERTIES EXPORT_NAME rt)
add_library(sarrt::rt ALIAS sarrt)
install(TARGETS sarrt EXPORT sarrtTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT rt
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/rt/include/sarrt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT rt FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(EXPORT sarrtTargets NAMESPACE sarrt:: DESTINATION ${SARRT_CMAKE_DIR} COMPONENT rt)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/sarrtConfig.cmake.in
  ${PROJECT_BINARY_DIR}/package/sarrtConfig.cmake INSTALL_DESTINATION ${SARRT_CMAKE_DIR}
  NO_SET_AND_CHECK_MACRO)
# 0.x: a minor release may break the API (CHANGELOG.md), so 0.2 accepts 0.2.* only.
# Not ARCH_INDEPENDENT: a package built for another pointer size is refused.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/sarrtConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/sarrtConfig.cmake ${PROJECT_BINARY_DIR}/package/sarrtConfigVersion.cmake
        DESTINATION ${SARRT_CMAKE_DIR} COMPONENT rt)

# pkg-config: the prefix is the one given at install time (cmake --install
# --prefix P writes P into sarrt.pc), so the file is written by the install step.
set(SARRT_PC_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
foreach(d INCLUDEDIR LIBDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${d}}")
    set(SARRT_PC_${d} "${CMAKE_INSTALL_${d}}")
  else()
    set(SARRT_PC_${d} "\${prefix}/${CMAKE_INSTALL_${d}}")
  endif()
endforeach()
# The profile's definitions (those rt exports to its users), so that code
# built with `pkg-config --cflags` sees the same config.hpp as the library.
get_target_property(SARRT_IFACE_DEFS sarrt INTERFACE_COMPILE_DEFINITIONS)
set(SARRT_PC_DEFINES "")
if(SARRT_IFACE_DEFS)
  foreach(d ${SARRT_IFACE_DEFS})
    string(APPEND SARRT_PC_DEFINES " -D${d}")
  endforeach()
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/sarrt.pc.in ${PROJECT_BINARY_DIR}/package/sarrt.pc.in @ONLY)
install(CODE "
  file(READ \"${PROJECT_BINARY_DIR}/package/sarrt.pc.in\" pc)
  string(REPLACE \"%SARRT_INSTALL_PREFIX%\" \"\${CMAKE_INSTALL_PREFIX}\" pc \"\${pc}\")
  file(WRITE \"${PROJECT_BINARY_DIR}/package/sarrt.pc\" \"\${pc}\")" COMPONENT rt)
install(FILES ${PROJECT_BINARY_DIR}/package/sarrt.pc DESTINATION ${SARRT_PC_DIR} COMPONENT rt)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/CITATION.cff ${PROJECT_SOURCE_DIR}/CHANGELOG.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT rt)

# Host tools: a separate component, never part of the sarrt::rt export.
foreach(t sar-precompute sar-map sar-fit sar-hil sar-node sar-experiment)
  if(TARGET ${t})
    install(TARGETS ${t} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT host)
  endif()
endforeach()

if(SARRT_TESTS)
  add_test(NAME sarrt_version_matches_project
           COMMAND ${CMAKE_COMMAND} -DEXPECTED=${PROJECT_VERSION}
                   -DHEADER=${PROJECT_SOURCE_DIR}/rt/include/sarrt/version.h
                   -DCFF=${PROJECT_SOURCE_DIR}/CITATION.cff -P ${CMAKE_CURRENT_LIST_DIR}/check_version.cmake)
endif()
