# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Tests that travel (included by tests/CMakeLists.txt): the committed packs of
# tests/data/packs/ (tools/make_test_packs, from tests/data/missions/) need no
# CHOLMOD or GDAL at test time, so every preset with tests runs the rt tests
# on them (tests/test_*_packs.cpp, also under qemu-aarch64: the emulator
# reads the source tree's files by their absolute paths), the examples and
# the pack2c C check.
set(SARRT_TEST_PACK_DIR ${PROJECT_SOURCE_DIR}/tests/data/packs)
target_compile_definitions(sarrt_test_support PUBLIC SARRT_TEST_PACK_DIR="${SARRT_TEST_PACK_DIR}")

# Rebuilding the committed packs gives the same bytes (host: needs sar-precompute).
if(SARRT_HOST_TOOLS)
  add_test(NAME test_packs_up_to_date
           COMMAND ${PROJECT_SOURCE_DIR}/tools/make_test_packs --check --precompute $<TARGET_FILE:sar-precompute>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/test_packs)
endif()

# tools/pack2c.py --lang c: its output compiles as strict C99 and initializes.
find_program(SARRT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)  # Debian python3
set(SARRT_PACK2C_C ${CMAKE_CURRENT_BINARY_DIR}/pack2c/rt12x8p_pack.c)
add_custom_command(OUTPUT ${SARRT_PACK2C_C}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/pack2c
  COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pack2c.py --lang c ${SARRT_TEST_PACK_DIR}/rt12x8p.sarpack
          ${SARRT_PACK2C_C} sarrt_test_pack
  DEPENDS ${SARRT_TEST_PACK_DIR}/rt12x8p.sarpack ${PROJECT_SOURCE_DIR}/tools/pack2c.py
  COMMENT "pack2c --lang c rt12x8p.sarpack")
add_executable(pack2c_c ${CMAKE_CURRENT_SOURCE_DIR}/pack2c_main.c ${SARRT_PACK2C_C})
set_target_properties(pack2c_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(pack2c_c PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(pack2c_c PRIVATE sarrt)
add_test(NAME pack2c_c COMMAND pack2c_c ${SARRT_TEST_PACK_DIR}/rt12x8p.sarpack 96)

# examples/: built in the tree (C99 and C++17, pedantic) and run on a committed
# pack: the C and C++ APIs make the same decisions.
set(SARRT_EXAMPLES_DIR ${PROJECT_SOURCE_DIR}/examples)
set(SARRT_EXAMPLE_PACK ${SARRT_TEST_PACK_DIR}/rt16x12.sarpack)
add_executable(example_search_c ${SARRT_EXAMPLES_DIR}/search.c)
set_target_properties(example_search_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
add_executable(example_search_cpp ${SARRT_EXAMPLES_DIR}/search.cpp)
foreach(t example_search_c example_search_cpp)
  target_compile_options(${t} PRIVATE -Wall -Wextra -pedantic -Werror)
  target_link_libraries(${t} PRIVATE sarrt)
endforeach()
string(REPLACE ";" " " SARRT_EMULATOR_STR "${CMAKE_CROSSCOMPILING_EMULATOR}")
add_test(NAME examples_agree
         COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${SARRT_EMULATOR_STR}" -DC_EXE=$<TARGET_FILE:example_search_c>
                 -DCXX_EXE=$<TARGET_FILE:example_search_cpp> -DPACK=${SARRT_EXAMPLE_PACK}
                 -P ${SARRT_EXAMPLES_DIR}/compare_examples.cmake)
# The README's quick start is the marked region of examples/search.c, verbatim.
add_test(NAME readme_quickstart_is_example
         COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DEXAMPLE=${SARRT_EXAMPLES_DIR}/search.c
                 -P ${SARRT_EXAMPLES_DIR}/check_readme.cmake)
# The installed package in a fresh prefix, as a user builds against it (host
# compilers; not in sanitizer builds, whose libsarrt.a needs the ASan runtime).
if(NOT CMAKE_CROSSCOMPILING AND NOT SARRT_SANITIZE)
  add_test(NAME examples_installed
           COMMAND ${SARRT_EXAMPLES_DIR}/test_installed.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${SARRT_EXAMPLE_PACK} ${CMAKE_CURRENT_BINARY_DIR}/examples_installed
                   ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER})
  set_tests_properties(examples_installed PROPERTIES TIMEOUT 300)
endif()
