# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# The examples as a project of their own, built against an installed sarrt:
#   cmake --install build/release --prefix PREFIX --component rt
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-examples
#   build-examples/search_c PACK; build-examples/search_cpp PACK; build-examples/regions_c PACK
# (CTest examples_installed does this in a fresh prefix, and builds search.c
# with the pkg-config line of the README too: examples/test_installed.sh.)
cmake_minimum_required(VERSION 3.20)
project(sarrt_examples LANGUAGES C CXX)
find_package(sarrt 0.2 REQUIRED)

add_executable(search_c search.c)
set_target_properties(search_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(search_c PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(search_c PRIVATE sarrt::rt)

add_executable(search_cpp search.cpp)
set_target_properties(search_cpp PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(search_cpp PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(search_cpp PRIVATE sarrt::rt)

add_executable(regions_c regions.c)
set_target_properties(regions_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(regions_c PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(regions_c PRIVATE sarrt::rt)
