// node_main.cpp: the HIL node on the Cortex-M7 (QEMU mps2-an500): hil/device's
// run_node over CMSDK APB UART0, with the scenario's pack in flash (a const
// array from tools/pack2c.py, used in place: NodeBuffers::rom_pack; the
// 963 KiB Workspace leaves no RAM for a downloaded copy). The harness's
// SAR_PACK_BEGIN only checks size + CRC; a BEGIN of another pack is refused.
// QEMU maps UART0 to -serial (stdio, a pipe or a socket); diagnostics go to
// semihosting SYS_WRITE0 (QEMU's stderr), so the serial stream carries only
// MAVLink. The loop never returns (a UART has no end of stream): the harness
// terminates QEMU.
//
// UART0 (QEMU hw/char/cmsdk-apb-uart.c, mps2-an500 at 0x40004000): DATA +0,
// STATE +4 (bit0 TX full, bit1 RX full), CTRL +8 (bit0 TX enable, bit1 RX
// enable), BAUDDIV +0x10 (QEMU ignores values below 16). One byte of buffer
// each way: RX is polled byte by byte, TX waits while TX full.
// Time: APB timer 0 (25 MHz, m7::timer_ticks) extended to 64 bits.
#include "node.hpp"
#include "semihost.hpp"

extern "C" const unsigned char sarrt_pack[];
extern "C" const std::size_t sarrt_pack_len;

namespace {

struct CmsdkUart {
  volatile std::uint32_t data, state, ctrl, intstatus, bauddiv;
};
CmsdkUart* const kUart0 = reinterpret_cast<CmsdkUart*>(0x40004000u);
constexpr std::uint32_t kTxFull = 1u, kRxFull = 2u;

sarrt::Workspace g_ws;

// 64-bit tick count from the 32-bit timer 0 (wraps every 171.8 s at 25 MHz;
// read at least once per read() call and per decision, far more often).
std::uint64_t ticks64() noexcept {
  static std::uint32_t last = 0;
  static std::uint64_t high = 0;
  const std::uint32_t t = m7::timer_ticks();
  if (t < last) high += 1ull << 32;
  last = t;
  return high | t;
}
std::uint64_t clock_ns(void*) { return ticks64() * 40u; }

class UartStream final : public sarrt_hil::ByteStream {
 public:
  UartStream() noexcept {
    kUart0->ctrl = 0;
    kUart0->bauddiv = 16;  // the smallest QEMU accepts (pclk 25 MHz / 16)
    kUart0->ctrl = 3;      // TX and RX enable, no interrupts
  }
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override {
    const std::uint64_t t0 = now_ms();
    std::int32_t n = 0;
    for (;;) {
      if ((kUart0->state & kRxFull) != 0u) {
        dst[n++] = static_cast<std::uint8_t>(kUart0->data);
        if (n == max) break;
        continue;
      }
      // Whatever has arrived goes to the (streaming) decoder at once.
      if (n > 0 || now_ms() - t0 >= timeout_ms) break;
    }
    watch_stack();
    return n;
  }
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override {
    for (std::int32_t i = 0; i < n; ++i) {
      while ((kUart0->state & kTxFull) != 0u) {
      }
      kUart0->data = src[i];
    }
    return n;
  }
  std::uint64_t now_ms() noexcept override { return ticks64() / 25000u; }

 private:
  std::uint32_t high_water_ = 0;
  std::uint64_t last_check_ms_ = 0;
  // Reports the stack high-water mark (semihosting) when it grows; checked at
  // most once a second (the scan reads the 12 KiB stack).
  void watch_stack() noexcept {
    const std::uint64_t t = now_ms();
    if (t - last_check_ms_ < 1000) return;
    last_check_ms_ = t;
    const std::uint32_t h = m7::stack_high_water();
    if (h <= high_water_) return;
    high_water_ = h;
    m7::Line l;
    l.str("sarrt-m7-node: stack high-water ").u64(h).str(" of ").u64(m7::stack_size()).str(" bytes");
    l.emit();
  }
};

}  // namespace

int main() {
  m7::Line l;
  l.str("sarrt-m7-node: pack ").u64(sarrt_pack_len).str(" bytes in flash; MAVLink v2 on UART0");
  l.emit();
  UartStream io;
  sarrt_hil::NodeBuffers buf{&g_ws, nullptr, 0, sarrt_pack_len, sarrt_pack};
  sarrt::Clock clock{clock_ns, nullptr};
  sarrt_hil::NodeStats st{};
  sarrt_hil::run_node(io, buf, &clock, &st);
  return 0;
}
