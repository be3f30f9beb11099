// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// h743.hpp: the RAM blocks of the STM32H743 layout (h743.ld) as placement
// attributes for static objects. Each puts a zero-initialized object into the
// block's NOLOAD section, which startup.cpp zeroes before main. Objects
// without one go to .bss / .data, also in DTCM.
#pragma once

#define SARRT_M7_IN_DTCM __attribute__((section(".dtcm_bss")))
#define SARRT_M7_IN_AXI __attribute__((section(".axi_bss")))
#define SARRT_M7_IN_SRAM123 __attribute__((section(".sram123_bss")))
#define SARRT_M7_IN_SRAM4 __attribute__((section(".sram4_bss")))
