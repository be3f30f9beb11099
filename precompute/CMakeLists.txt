# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Host-only: mission parsing, GIS, ordering + symbolic factorization, pack writer.
# May allocate and throw. SuiteSparse and GDAL are used here only, never in rt/.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(CAMD_LIBRARY camd REQUIRED)
find_library(COLAMD_LIBRARY colamd REQUIRED)
find_library(CCOLAMD_LIBRARY ccolamd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(GDAL CONFIG REQUIRED)

add_library(suitesparse_cholmod INTERFACE)
target_include_directories(suitesparse_cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(suitesparse_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${AMD_LIBRARY} ${CAMD_LIBRARY}
  ${COLAMD_LIBRARY} ${CCOLAMD_LIBRARY} ${METIS_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

file(GLOB SARRT_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sarrt_host STATIC ${SARRT_HOST_SOURCES})
target_include_directories(sarrt_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sarrt_host PUBLIC sarrt suitesparse_cholmod tomlplusplus::tomlplusplus
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt GDAL::GDAL)
target_link_libraries(sarrt_host PRIVATE sarrt_eigen)  # prior predictive checks: sparse Cholesky of Q
target_compile_options(sarrt_host PRIVATE -Wall -Wextra -Werror)

# Command-line programs: precompute/cli/<name>.cpp -> executable <name>.
file(GLOB SARRT_HOST_CLIS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
foreach(src ${SARRT_HOST_CLIS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sarrt_host)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
endforeach()
