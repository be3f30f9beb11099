// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// semihost.hpp: raw ARM semihosting for the Cortex-M7 firmware (bkpt 0xAB),
// and a tiny heap-free line formatter. No newlib stdio (it allocates).
// QEMU prints SYS_WRITE0 text on its stderr; SYS_EXIT_EXTENDED's code is
// QEMU's exit code, which CTest reads.
#pragma once
#include <cstddef>
#include <cstdint>

namespace m7 {

/// SYS_WRITE0: writes a NUL-terminated string. Blocking, O(length).
void write0(const char* s) noexcept;
/// SYS_EXIT_EXTENDED (ADP_Stopped_ApplicationExit, code): ends the program.
[[noreturn]] void exit(int code) noexcept;

/// Virtual time in CMSDK APB timer 0 ticks (25 MHz on mps2-an500). Under
/// QEMU -icount shift=0 one instruction is 1 ns, so ticks * 40 is the
/// instruction count (to within 40). Starts the timer on first use.
std::uint32_t timer_ticks() noexcept;

/// Bytes of the stack ever used (painted at reset, scanned now) and its size.
std::uint32_t stack_high_water() noexcept;
std::uint32_t stack_size() noexcept;

/// A fixed 256-byte line buffer; appends truncate silently.
class Line {
 public:
  Line& str(const char* s) noexcept;
  Line& u64(std::uint64_t v) noexcept;
  Line& i64(std::int64_t v) noexcept;
  Line& hex64(std::uint64_t v) noexcept;
  Line& f6(double v) noexcept;  ///< fixed point, 6 decimals (finite |v| < 1e12), for humans
  const char* c_str() noexcept;
  void emit() noexcept;         ///< write0 plus "\n", then clears
 private:
  char buf_[256];
  std::size_t n_ = 0;
  Line& put(char c) noexcept;
};

}  // namespace m7
