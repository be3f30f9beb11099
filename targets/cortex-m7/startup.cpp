// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// startup.cpp: vector table and reset handler of the Cortex-M7 firmware.
// Reset: enable the FPU (CPACR CP10/CP11 full access, then dsb/isb) before
// any floating-point instruction, copy .data from flash, zero every RAM block's
// .bss (the linker script's zero table: .bss and, in h743.ld, .dtcm_bss,
// .axi_bss, .sram123_bss, .sram4_bss), run the static constructors, call
// main, exit through semihosting with its result.
// No heap, no C library start-up (-nostartfiles).
#include <cstdint>

#include "semihost.hpp"

extern "C" {
extern std::uint32_t __data_start, __data_end, __data_load, __stack_top, __stack_limit;
struct ZeroRange {
  std::uint32_t* start;
  std::uint32_t* end;
};
extern const ZeroRange __zero_table_start[];
extern const ZeroRange __zero_table_end[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void Reset_Handler();
void Fault_Handler();
void Default_Handler();
// Referenced by libgcc/newlib init code paths we never run (see docs/targets.md).
void _init() {}
void _fini() {}
}

namespace {
constexpr std::uint32_t kStackPaint = 0xA5A5A5A5u;
}

std::uint32_t m7::stack_high_water() noexcept {
  const std::uint32_t* p = &__stack_limit;
  while (p < &__stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) - reinterpret_cast<std::uintptr_t>(p));
}
std::uint32_t m7::stack_size() noexcept {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_limit));
}

extern "C" [[noreturn]] __attribute__((used)) void sarrt_c_reset() {
  // Plain word loops (volatile pointers keep GCC from calling memcpy/memset
  // before .data exists; the speed of start-up is irrelevant).
  volatile std::uint32_t* src = &__data_load;
  for (volatile std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (const ZeroRange* z = __zero_table_start; z < __zero_table_end; ++z)
    for (volatile std::uint32_t* dst = z->start; dst < z->end;) *dst++ = 0;
  // Paint the free stack for the high-water mark (m7::stack_high_water).
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* p = &__stack_limit; p < sp - 16;) *p++ = kStackPaint;
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  m7::exit(main());
}

extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"     // CPACR
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"  // CP10, CP11: full access
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "ldr r0, =__stack_top\n"
      "mov sp, r0\n"
      "b sarrt_c_reset\n");
}

extern "C" void Fault_Handler() {
  m7::write0("sarrt firmware: fault (HardFault/MemManage/BusFault/UsageFault)\n");
  m7::exit(255);
}
extern "C" void Default_Handler() {
  m7::write0("sarrt firmware: unexpected interrupt\n");
  m7::exit(254);
}

using Vector = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Vector g_vectors[16] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    Default_Handler,  // NMI
    Fault_Handler,    // HardFault
    Fault_Handler,    // MemManage
    Fault_Handler,    // BusFault
    Fault_Handler,    // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    Default_Handler,  // SVC
    Default_Handler,  // DebugMon
    nullptr,
    Default_Handler,  // PendSV
    Default_Handler,  // SysTick
};
