// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// node_main.cpp: the HIL node on the Cortex-M7 (QEMU mps2-an500): hil/device's
// run_node over CMSDK APB UART0, with the scenario's pack in flash (a const
// array from tools/pack2c.py, used in place: NodeBuffers::rom_pack; the
// H743 RAM blocks hold the runtime's pieces, with no room for a downloaded copy). The harness's
// SAR_PACK_BEGIN only checks size + CRC; a BEGIN of another pack is refused.
// QEMU maps UART0 to -serial (stdio, a pipe or a socket); diagnostics go to
// semihosting SYS_WRITE0 (QEMU's stderr), so the serial stream carries only
// MAVLink. The loop never returns (a UART has no end of stream): the harness
// terminates QEMU.
//
// UART0 (QEMU hw/char/cmsdk-apb-uart.c, mps2-an500 at 0x40004000): DATA +0,
// STATE +4 (bit0 TX full, bit1 RX full), CTRL +8 (bit0 TX enable, bit1 RX
// enable, bit3 RX interrupt enable), INTSTATUS/INTCLEAR +0xC (bit1 RX),
// BAUDDIV +0x10 (QEMU ignores values below 16). One byte of buffer each way.
// Reception is interrupt-driven (UART0 RX is IRQ 0 on mps2-an500): the
// handler moves each byte into a 4 KiB ring buffer, so bytes that arrive
// while the main loop runs update() and plan() are kept, not left in (or
// lost from) the one-byte register. TX waits while TX full.
// Heartbeat: from the SysTick interrupt (100 Hz tick, one HEARTBEAT per
// second of timer 0), not from the main loop, so it goes on during a long decision;
// frames are serialised by masking the SysTick priority (BASEPRI) while the
// loop writes one, so the UART RX interrupt (priority 0) is never masked.
// The vector table is copied to RAM (VTOR) with the two handlers added; the
// flash table of startup.cpp has only the core exceptions.
// Time: APB timer 0 (25 MHz, m7::timer_ticks) extended to 64 bits.
// Journal: flash_journal.hpp in the `.journal` sector (m7.ld): every session
// and accepted observation is programmed before the node answers; after a
// reset (SYSRESETREQ, or QEMU's system_reset) the node mounts it, replays it
// on the flash pack (heartbeat MAV_STATE_BOOT meanwhile) and reports the
// observations it holds (heartbeat custom_mode, SAR_PACK_ACK). A cold start
// on QEMU finds the sector zeroed: no header, so it is formatted.
#include "flash_journal.hpp"
#include "node.hpp"
#include "h743.hpp"
#include "h743_memory.hpp"
#include "semihost.hpp"

extern "C" const unsigned char sarrt_pack[];
extern "C" const std::size_t sarrt_pack_len;
extern "C" std::uint8_t __journal_start[], __journal_end[];

namespace {

struct CmsdkUart {
  volatile std::uint32_t data, state, ctrl, intstatus, bauddiv;
};
CmsdkUart* const kUart0 = reinterpret_cast<CmsdkUart*>(0x40004000u);
constexpr std::uint32_t kTxFull = 1u, kRxFull = 2u;


// ---- interrupts ---------------------------------------------------------------
volatile std::uint32_t* const kVtor = reinterpret_cast<volatile std::uint32_t*>(0xE000ED08u);
volatile std::uint32_t* const kNvicIser0 = reinterpret_cast<volatile std::uint32_t*>(0xE000E100u);
volatile std::uint8_t* const kNvicIpr = reinterpret_cast<volatile std::uint8_t*>(0xE000E400u);
volatile std::uint32_t* const kShpr3 = reinterpret_cast<volatile std::uint32_t*>(0xE000ED20u);
struct SysTickRegs {
  volatile std::uint32_t csr, rvr, cvr, calib;
};
SysTickRegs* const kSysTick = reinterpret_cast<SysTickRegs*>(0xE000E010u);
constexpr std::uint32_t kUart0RxIrq = 0;
constexpr std::uint32_t kSysTickPriority = 0x80;  // below the UART's 0

using Vector = void (*)();
alignas(256) Vector g_ram_vectors[16 + 32];

// RX ring buffer (single producer: the ISR; single consumer: the loop). In
// SRAM4 beside the part data: DTCM holds the stack and factor segment 1
// (h743_memory.cpp), and 4 KiB more there would leave it < 10 % free.
constexpr std::uint32_t kRing = 4096;
SARRT_M7_IN_SRAM4 std::uint8_t g_ring[kRing];
volatile std::uint32_t g_head = 0, g_tail = 0;  // head: written by the ISR
volatile std::uint32_t g_rx_dropped = 0, g_rx_isr_bytes = 0;

extern "C" void uart0_rx_handler() {
  // Clear the RX interrupt BEFORE draining: a byte that arrives after the
  // last check then raises it again. (Clearing after the drain lost that
  // interrupt: the one-byte holding register stayed full, the UART took no
  // more bytes and the node went deaf: hil_link_m7 hung intermittently.)
  kUart0->intstatus = 2u;
  while ((kUart0->state & kRxFull) != 0u) {
    const std::uint8_t b = static_cast<std::uint8_t>(kUart0->data);
    const std::uint32_t h = g_head;
    if (h - g_tail < kRing) {
      g_ring[h % kRing] = b;
      g_head = h + 1;
    } else {
      g_rx_dropped = g_rx_dropped + 1;
    }
    g_rx_isr_bytes = g_rx_isr_bytes + 1;
  }
}

class BasepriLock final : public sarrt_hil::FrameLock {
 public:
  void lock() noexcept override {
    std::uint32_t old;
    asm volatile("mrs %0, basepri" : "=r"(old));
    saved_ = old;
    const std::uint32_t v = kSysTickPriority;
    asm volatile("msr basepri_max, %0" ::"r"(v) : "memory");
  }
  void unlock() noexcept override { asm volatile("msr basepri, %0" ::"r"(saved_) : "memory"); }

 private:
  std::uint32_t saved_ = 0;
};

sarrt_hil::NodeLink* g_link = nullptr;
std::uint32_t g_last_heartbeat = 0;  // timer 0 ticks (ISR only)
std::uint8_t g_last_ready = 0xFF;    // the state the last heartbeat reported (ISR only)
// Every 10 ms; a HEARTBEAT when a second has passed on timer 0 (the clock of
// now_ms and decide_us; the 32-bit difference is right across a wrap), and at
// once when the node's state changed (the end of a journal replay is
// announced within a tick, with the observations it holds, not up to a
// second later after the harness's next observation).
extern "C" void systick_handler() {
  const std::uint32_t t = m7::timer_ticks();
  if (g_link == nullptr) return;
  const std::uint8_t r = g_link->ready.load(std::memory_order_relaxed);
  if (t - g_last_heartbeat >= 25000000u || r != g_last_ready) {
    g_last_heartbeat = t;
    g_last_ready = r;
    g_link->heartbeat();
  }
}

void install_interrupts() noexcept {
  const Vector* flash = reinterpret_cast<const Vector*>(*kVtor);
  for (int i = 0; i < 16; ++i) g_ram_vectors[i] = flash[i];
  for (int i = 16; i < 16 + 32; ++i) g_ram_vectors[i] = flash[2];  // unexpected IRQs: fault
  g_ram_vectors[15] = systick_handler;
  g_ram_vectors[16 + kUart0RxIrq] = uart0_rx_handler;
  asm volatile("dsb" ::: "memory");
  *kVtor = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(g_ram_vectors));
  asm volatile("dsb\n isb" ::: "memory");
  kNvicIpr[kUart0RxIrq] = 0;
  *kShpr3 = (*kShpr3 & 0x00FFFFFFu) | (kSysTickPriority << 24);
  *kNvicIser0 = 1u << kUart0RxIrq;
}

void start_heartbeat_timer() noexcept {
  kSysTick->rvr = 25000000u / 100u - 1u;  // 100 Hz at the 25 MHz core clock
  kSysTick->cvr = 0;
  kSysTick->csr = 7;  // enable, interrupt, processor clock
}

// 64-bit tick count from the 32-bit timer 0 (wraps every 171.8 s at 25 MHz;
// read at least once per read() call and per decision, far more often).
// Called from the loop and from the SysTick handler (a heartbeat's
// NodeLink::send reads now_ms): SysTick is masked meanwhile, or a tick read
// between the loop's read and its store of `last` looked like a wrap (a
// 171.8 s jump of the node's clock, seen as decide_us and as deadlines hit).
std::uint64_t ticks64() noexcept {
  static std::uint32_t last = 0;
  static std::uint64_t high = 0;
  std::uint32_t old;
  asm volatile("mrs %0, basepri" : "=r"(old));
  const std::uint32_t v = kSysTickPriority;
  asm volatile("msr basepri_max, %0" ::"r"(v) : "memory");
  const std::uint32_t t = m7::timer_ticks();
  if (t < last) high += 1ull << 32;
  last = t;
  const std::uint64_t r = high | t;
  asm volatile("msr basepri, %0" ::"r"(old) : "memory");
  return r;
}
std::uint64_t clock_ns(void*) { return ticks64() * 40u; }

class UartStream final : public sarrt_hil::ByteStream {
 public:
  UartStream() noexcept {
    kUart0->ctrl = 0;
    kUart0->bauddiv = 16;  // the smallest QEMU accepts (pclk 25 MHz / 16)
    kUart0->ctrl = 3u | 8u;  // TX and RX enable, RX interrupt
  }
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override {
    const std::uint64_t t0 = now_ms();
    // Bytes the RX interrupt took while the loop was away from read() (in
    // update/plan): with polled reception they would have waited in (or
    // overrun) the one-byte register.
    const std::uint32_t away = g_rx_isr_bytes - isr_at_exit_;
    rx_while_busy_ += away;
    if (away > rx_busy_max_) rx_busy_max_ = away;
    std::int32_t n = 0;
    for (;;) {
      while (n < max && g_tail != g_head) {
        const std::uint32_t t = g_tail;
        dst[n++] = g_ring[t % kRing];
        g_tail = t + 1;
      }
      // Whatever has arrived goes to the (streaming) decoder at once.
      if (n > 0 || now_ms() - t0 >= timeout_ms) break;
    }
    watch_stack();
    isr_at_exit_ = g_rx_isr_bytes;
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
  std::uint32_t isr_at_exit_ = 0, rx_while_busy_ = 0, rx_busy_max_ = 0, reported_busy_ = 0;
  std::uint64_t last_check_ms_ = 0;
  // Reports the stack high-water mark (semihosting) when it grows; checked at
  // most once a second (the scan reads the 12 KiB stack).
  void watch_stack() noexcept {
    const std::uint64_t t = now_ms();
    if (t - last_check_ms_ < 1000) return;
    last_check_ms_ = t;
    if (rx_while_busy_ != reported_busy_) {
      reported_busy_ = rx_while_busy_;
      m7::Line r;
      r.str("sarrt-m7-node: rx interrupt took ").u64(rx_while_busy_).str(" bytes while the loop computed (max ")
          .u64(rx_busy_max_).str(" in one decision), ring drops ").u64(g_rx_dropped);
      r.emit();
    }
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
  install_interrupts();
  UartStream io;
  sarrt_hil::NodeConfig cfg;
  cfg.heartbeat_ms = 0;  // from SysTick
  static BasepriLock lock;
  static sarrt_hil::NodeLink link(io, cfg, &lock);
  g_link = &link;
  link.ready.store(2, std::memory_order_relaxed);  // MAV_STATE_BOOT until the journal is replayed
  // Starts timer 0 before the SysTick handler reads it (its start is lazy);
  // the first heartbeat goes out at the first tick (MAV_STATE_BOOT during a replay).
  g_last_heartbeat = m7::timer_ticks() - 25000000u;
  start_heartbeat_timer();
  static sarrt_hil::FlashSector sector(__journal_start, static_cast<std::size_t>(__journal_end - __journal_start));
  static sarrt_hil::FlashJournalStorage storage(sector);
  const sarrt_hil::FlashJournalStorage::Mount mounted = storage.mount();
  static sarrt_hil::Journal journal(storage);
#ifdef SARRT_M7_POWER_CUT_AT
  // Test build (sarrt-m7-node-powercut): on the cold start, the power fails
  // SARRT_M7_POWER_CUT_AT programmed bytes later, in the middle of a flash
  // word: the core resets there (SYSRESETREQ), leaving a torn record.
  if (mounted == sarrt_hil::FlashJournalStorage::Mount::kFormatted) {
    sector.set_power_budget(SARRT_M7_POWER_CUT_AT);
    sector.set_power_cut_hook(+[] {
      asm volatile("dsb" ::: "memory");
      *reinterpret_cast<volatile std::uint32_t*>(0xE000ED0Cu) = 0x05FA0004u;  // AIRCR: VECTKEY | SYSRESETREQ
      asm volatile("dsb" ::: "memory");
      for (;;) {
      }
    });
    m7::Line c;
    c.str("sarrt-m7-node: power cut (SYSRESETREQ) planned after ").u64(SARRT_M7_POWER_CUT_AT).str(" programmed bytes");
    c.emit();
  }
#endif
  {
    m7::Line j;
    if (mounted == sarrt_hil::FlashJournalStorage::Mount::kFormatted) {
      j.str("sarrt-m7-node: journal formatted (blank sector)");
    } else {
      const std::uint32_t held = journal.recover();  // run_node recovers again (idempotent)
      j.str("sarrt-m7-node: journal holds ").u64(journal.have_session() ? 1u : 0u).str(" session, ").u64(held)
          .str(" observations; dropped ").u64(journal.dropped_bytes()).str(" torn bytes; ")
          .u64(storage.physical_slots_used()).str(" slots, ").u64(storage.cuts()).str(" truncations");
    }
    j.emit();
  }
  // The runtime's pieces in the H743's RAM blocks (h743_memory.cpp), sized
  // for the flash pack (a line says why if they do not fit it).
  (void)m7::h743_memory_fits(sarrt_pack, sarrt_pack_len);
  sarrt_hil::NodeBuffers buf{nullptr, nullptr, 0, sarrt_pack_len, sarrt_pack};
  buf.mem = &m7::h743_memory();
  buf.journal = mounted == sarrt_hil::FlashJournalStorage::Mount::kFailed ? nullptr : &journal;
  sarrt::Clock clock{clock_ns, nullptr};
  sarrt_hil::NodeStats st{};
  sarrt_hil::run_node(link, buf, &clock, &st);
  return 0;
}
