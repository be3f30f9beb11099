# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Cortex-M7 instructions per API call (targets/cortex-m7/calls_main.cpp under
# QEMU -icount shift=0): the images, and the CTests that fail when a measured
# worst case exceeds the bound published in bench/call_bounds.json
# (tools/footprint --icount-m7 writes the table and the bounds). Read after
# firmware.cmake (its m7_firmware() and packs).
# demo: every cap 1..12 and plans of 1k / 10k / 100k iterations over the demo
# observation sequence; bayreuth (the 50 x 33 pack, label slow): the same on
# the first 10 steps, the largest plan budget on the first 2.
m7_firmware(sarrt-m7-calls-demo PACK demo SOURCES ${M7_DIR}/calls_main.cpp
            DEFINES SARRT_M7_CALLS_STEPS=8 SARRT_M7_CALLS_CAPS=12 "SARRT_M7_CALLS_PLANS=1000,10000,100000"
                    SARRT_M7_CALLS_PLAN_STEPS=2)
m7_firmware(sarrt-m7-calls-bayreuth PACK bayreuth SOURCES ${M7_DIR}/calls_main.cpp
            DEFINES SARRT_M7_CALLS_STEPS=10 SARRT_M7_CALLS_CAPS=12 "SARRT_M7_CALLS_PLANS=1000,10000,100000"
                    SARRT_M7_CALLS_PLAN_STEPS=2)
foreach(case demo bayreuth)
  add_test(NAME icount_bounds_m7_${case}
           COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/footprint --build ${CMAKE_BINARY_DIR}
                   --icount-m7-check ${case})
endforeach()
set_tests_properties(icount_bounds_m7_demo PROPERTIES TIMEOUT 600)
set_tests_properties(icount_bounds_m7_bayreuth PROPERTIES TIMEOUT 3600 LABELS slow)
