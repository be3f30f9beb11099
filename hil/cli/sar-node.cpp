// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-node: the runtime as a separate process, talking MAVLink v2 over a
// byte stream (hil/device/node.hpp): stdin/stdout (default), UDP, TCP or a
// serial device (--link, hil/src/transport.hpp). The node loop is the device
// code; this file supplies the stream, a clock, a heartbeat thread and
// static memory (two pack buffers: a new pack never overwrites the live one).
//   sar-node [--pack FILE] [--link udpin:127.0.0.1:14540] [--sysid 1 --compid 191 --autopilot-compid 1]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "link.hpp"
#include "sarrt_host/cli.hpp"
#include "node.hpp"
#include "state_file.hpp"
#include "transport.hpp"

namespace {
constexpr std::size_t kPackCap = 8u << 20;  // host: up to 8 MiB packs
std::uint64_t g_pack[kPackCap / 8];
std::uint64_t g_pack2[kPackCap / 8];
std::uint32_t g_bits[sarrt_hil::chunk_bitmap_words(kPackCap)];
sarrt::Workspace g_ws;
std::uint64_t now_ns(void*) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}
class MutexLock final : public sarrt_hil::FrameLock {
 public:
  void lock() noexcept override { mu_.lock(); }
  void unlock() noexcept override { mu_.unlock(); }

 private:
  std::mutex mu_;
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sar-node: the sarrt runtime as a MAVLink onboard-computer component (hil/README.md)"};
  sarrt_host::capture_defaults(app);
  std::string pack_file, link_spec = "stdio";
  sarrt_hil::NodeConfig cfg;
  int sysid = cfg.sysid, compid = cfg.compid;
  app.add_option("--pack", pack_file, "preload this pack (as from flash); a BEGIN with its size and CRC skips the transfer");
  app.add_option("--link", link_spec,
                 "stdio | udpin:HOST:PORT | udp:HOST:PORT | tcpin:HOST:PORT | tcp:HOST:PORT | serial:PATH:BAUD | "
                 "pty:PATH:BAUD")
      ->capture_default_str();
  app.add_option("--sysid", sysid, "MAVLink system id (the vehicle's: sar-hil --sysid)")
      ->check(sarrt_host::within(1, 255))
      ->capture_default_str();
  app.add_option("--compid", compid, "MAVLink component id (191 = MAV_COMP_ID_ONBOARD_COMPUTER)")
      ->check(sarrt_host::within(1, 255))
      ->capture_default_str();
  int autopilot_compid = cfg.autopilot_compid, peer_sysid = cfg.peer_sysid, peer_compid = cfg.peer_compid;
  app.add_option("--autopilot-compid", autopilot_compid,
                 "component id of the vehicle's autopilot in --sysid (setpoints go to it; its GPS_GLOBAL_ORIGIN "
                 "is the local origin); sar-hil --compid when the harness emulates the autopilot")
      ->check(sarrt_host::within(1, 255))
      ->capture_default_str();
  app.add_option("--peer-sysid", peer_sysid,
                 "take SAR_* commands only from this system (sar-hil --sysid); 0: any, counted 'foreign' otherwise")
      ->check(sarrt_host::within(0, 255))
      ->capture_default_str();
  app.add_option("--peer-compid", peer_compid, "take SAR_* commands only from this component (sar-hil --compid); 0: any")
      ->check(sarrt_host::within(0, 255))
      ->capture_default_str();
  app.add_option("--max-plan-iters", cfg.max_plan_iters, "largest plan_iters a BEGIN may ask")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 31))
      ->capture_default_str();
  app.add_option("--max-update-iters", cfg.max_update_iters, "largest update_iters a BEGIN may ask")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{10000}))
      ->capture_default_str();
  app.add_option("--deadline-ms", cfg.decision_deadline_ms, "deadline of one decision (update + plan); 0: none")
      ->check(CLI::Range(0u, 3600000u))
      ->capture_default_str();
  std::string state_dir;
  app.add_option("--state-dir", state_dir,
                 "keep the journal (DIR/journal) and the last transferred pack (DIR/pack) here: a restarted node "
                 "replays its mission and the harness resumes without resending the pack");
  bool stats_flag = std::getenv("SAR_NODE_STATS") != nullptr;
  app.add_flag("--stats", stats_flag, "print the link counters on exit (also SAR_NODE_STATS=1)");
  sarrt_host::apply_cli_conventions(app, "sar-node");
  CLI11_PARSE(app, argc, argv);
  cfg.sysid = static_cast<std::uint8_t>(sysid);
  cfg.compid = static_cast<std::uint8_t>(compid);
  cfg.autopilot_compid = static_cast<std::uint8_t>(autopilot_compid);
  cfg.peer_sysid = static_cast<std::uint8_t>(peer_sysid);
  cfg.peer_compid = static_cast<std::uint8_t>(peer_compid);
  std::size_t preloaded = 0;
  std::unique_ptr<sarrt_hil::FileJournalStorage> jstore;
  std::unique_ptr<sarrt_hil::Journal> journal;
  std::string stored_pack;
  if (!state_dir.empty()) {
    try {
      std::filesystem::create_directories(state_dir);
      jstore = std::make_unique<sarrt_hil::FileJournalStorage>(state_dir + "/journal");
      journal = std::make_unique<sarrt_hil::Journal>(*jstore);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sar-node: error: %s\n", e.what());
      return 1;
    }
    stored_pack = state_dir + "/pack";
    if (pack_file.empty() && std::filesystem::exists(stored_pack)) pack_file = stored_pack;
  }
  if (!pack_file.empty()) {
    std::ifstream f(pack_file, std::ios::binary);
    if (!f) {
      std::fprintf(stderr, "sar-node: cannot read %s\n", pack_file.c_str());
      return 1;
    }
    f.read(reinterpret_cast<char*>(g_pack), kPackCap);
    preloaded = static_cast<std::size_t>(f.gcount());
  }
  std::signal(SIGPIPE, SIG_IGN);  // a closed pipe is a write error, reported below
  std::unique_ptr<sarrt_hil::HostStream> io;
  try {
    io = sarrt_hil::open_transport(link_spec);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sar-node: error: %s\n", e.what());
    return 1;
  }
  // Heartbeats at 1 Hz from their own thread, whatever the loop computes.
  const std::uint32_t hb_ms = cfg.heartbeat_ms;
  cfg.heartbeat_ms = 0;
  MutexLock lock;
  sarrt_hil::NodeLink link(*io, cfg, &lock);
  std::atomic<bool> done{false};
  std::thread hb([&] {
    // On a fixed schedule (not "sleep 1 s after each"): a busy machine delays
    // a wake-up, never the next heartbeat's due time.
    auto due = std::chrono::steady_clock::now();
    while (!done.load()) {
      if (!link.heartbeat()) break;
      due += std::chrono::milliseconds(hb_ms);
      while (!done.load() && std::chrono::steady_clock::now() < due)
        std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + std::chrono::milliseconds(20)));
    }
  });
  sarrt_hil::NodeBuffers buf{&g_ws, g_pack, kPackCap, preloaded, nullptr, g_pack2, g_bits};
  buf.journal = journal.get();
  if (!stored_pack.empty()) {
    buf.ctx = &stored_pack;
    buf.on_pack_ready = [](void* ctx, const void* p, std::size_t n) {
      try {
        sarrt_hil::write_file_atomically(*static_cast<std::string*>(ctx), p, n);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sar-node: %s\n", e.what());
      }
    };
  }
  sarrt::Clock clock{now_ns, nullptr};
  sarrt_hil::NodeStats st{};
  sarrt_hil::run_node(link, buf, &clock, &st);
  done.store(true);
  hb.join();
  std::fprintf(stderr, "sar-node: link closed: %s; %u observations applied, %u replayed from the journal\n",
               io->closed_reason().empty() ? "write failed" : io->closed_reason().c_str(), st.observations_applied,
               st.replayed);
  if (stats_flag)
    std::fprintf(stderr,
                 "sar-node: frames in %u out %u, crc errors %u, seq gaps %u, observations %u, duplicates %u, "
                 "out of order %u, chunks %u (duplicate %u, stale %u), dropped v1 %u signed %u unknown %u "
                 "misaddressed %u foreign %u, packs refused %u switched %u, mean decision %.1f ms\n",
                 st.frames_in, st.frames_out, st.crc_errors, st.seq_gaps, st.observations_applied, st.duplicates,
                 st.out_of_order, st.chunks, st.chunks_duplicate, st.chunks_stale, st.v1_dropped, st.signed_dropped,
                 st.unknown_dropped, st.misaddressed, st.foreign, st.packs_refused, st.packs_switched,
                 st.observations_applied ? st.decide_us_total / 1000.0 / st.observations_applied : 0.0);
  return 0;
}
