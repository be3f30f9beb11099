// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Link traps of the H743 layout (h743.ld; firmware.cmake, CTests
// m7_link_trap_<block> and m7_link_fit_blocks).
// Trap: an array of SARRT_TRAP_BYTES in one block (SARRT_TRAP_IN, an
// attribute of h743.hpp; SARRT_TRAP_FLASH: constant data in FLASH), a few
// bytes more than the block can hold: the link must fail naming the block.
// Fit (SARRT_FIT): arrays of SARRT_FIT_<BLOCK> bytes in every block at once,
// each block full to within the test's slack: the link must succeed, so the
// limits the traps hit are the blocks' real sizes, not smaller ones. Run
// under QEMU with every RAM block filled with garbage first (CTest
// m7_zero_blocks), it exits with the number of arrays that startup.cpp did
// not zero completely (0 expected).
#include "h743.hpp"

#ifdef SARRT_FIT
namespace {
SARRT_M7_IN_DTCM volatile unsigned char g_dtcm[SARRT_FIT_DTCM];
SARRT_M7_IN_AXI volatile unsigned char g_axi[SARRT_FIT_AXI];
SARRT_M7_IN_SRAM123 volatile unsigned char g_sram123[SARRT_FIT_SRAM123];
SARRT_M7_IN_SRAM4 volatile unsigned char g_sram4[SARRT_FIT_SRAM4];
}  // namespace
extern const unsigned char g_flash[SARRT_FIT_FLASH];
const unsigned char g_flash[SARRT_FIT_FLASH] = {1};
namespace {
int not_zero(const volatile unsigned char* p, unsigned long n) {
  for (unsigned long i = 0; i < n; ++i)
    if (p[i] != 0) return 1;
  return 0;
}
}  // namespace
int main() {
  return not_zero(g_dtcm, SARRT_FIT_DTCM) + not_zero(g_axi, SARRT_FIT_AXI) + not_zero(g_sram123, SARRT_FIT_SRAM123) +
         not_zero(g_sram4, SARRT_FIT_SRAM4) + (static_cast<const volatile unsigned char*>(g_flash)[0] != 1);
}
#elif defined(SARRT_TRAP_FLASH)
extern const unsigned char g_trap[SARRT_TRAP_BYTES];
const unsigned char g_trap[SARRT_TRAP_BYTES] = {1};
int main() { return static_cast<const volatile unsigned char*>(g_trap)[SARRT_TRAP_BYTES - 1]; }
#else
namespace {
SARRT_TRAP_IN volatile unsigned char g_trap[SARRT_TRAP_BYTES];
}
int main() { return g_trap[SARRT_TRAP_BYTES - 1]; }
#endif
