// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include "semihost.hpp"

namespace m7 {
namespace {

constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t semihost(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// CMSDK APB timer 0 of the mps2 boards.
struct CmsdkTimer {
  volatile std::uint32_t ctrl, value, reload, intstatus;
};
CmsdkTimer* const kTimer0 = reinterpret_cast<CmsdkTimer*>(0x40000000u);
bool g_timer_on = false;

}  // namespace

void write0(const char* s) noexcept { semihost(kSysWrite0, s); }

void exit(int code) noexcept {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  for (;;) semihost(kSysExitExtended, block);
}

std::uint32_t timer_ticks() noexcept {
  if (!g_timer_on) {
    kTimer0->ctrl = 0;
    kTimer0->reload = 0xFFFFFFFFu;
    kTimer0->value = 0xFFFFFFFFu;
    kTimer0->ctrl = 1;  // enable, PCLK, no interrupt
    g_timer_on = true;
  }
  return 0xFFFFFFFFu - kTimer0->value;  // counts down
}

Line& Line::put(char c) noexcept {
  if (n_ + 1 < sizeof(buf_)) buf_[n_++] = c;
  return *this;
}
Line& Line::str(const char* s) noexcept {
  while (*s) put(*s++);
  return *this;
}
Line& Line::u64(std::uint64_t v) noexcept {
  char t[24];
  int k = 0;
  do {
    t[k++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v);
  while (k) put(t[--k]);
  return *this;
}
Line& Line::i64(std::int64_t v) noexcept {
  if (v < 0) {
    put('-');
    return u64(static_cast<std::uint64_t>(-(v + 1)) + 1u);
  }
  return u64(static_cast<std::uint64_t>(v));
}
Line& Line::hex64(std::uint64_t v) noexcept {
  for (int s = 60; s >= 0; s -= 4) put("0123456789abcdef"[(v >> s) & 0xF]);
  return *this;
}
Line& Line::f6(double v) noexcept {
  if (!(v == v)) return str("nan");
  if (v < 0) {
    put('-');
    v = -v;
  }
  if (v >= 1e12) return str("inf");
  const auto ip = static_cast<std::uint64_t>(v);
  auto fp = static_cast<std::uint64_t>((v - static_cast<double>(ip)) * 1e6 + 0.5);
  std::uint64_t ipart = ip;
  if (fp >= 1000000u) {
    fp -= 1000000u;
    ++ipart;
  }
  u64(ipart).put('.');
  for (std::uint64_t d = 100000u; d; d /= 10) put(static_cast<char>('0' + (fp / d) % 10));
  return *this;
}
const char* Line::c_str() noexcept {
  buf_[n_] = '\0';
  return buf_;
}
void Line::emit() noexcept {
  put('\n');
  write0(c_str());
  n_ = 0;
}

}  // namespace m7
