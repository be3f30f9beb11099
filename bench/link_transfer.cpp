// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// link_transfer: the pack transfer (sliding window, selective ACKs) of a
// scenario's pack over a pty pair with the baud rate emulated and over UDP
// loopback with 5 ms latency each way, with and without faults (loss,
// duplication, reordering). Not a CTest (it takes minutes):
//   build/release/hil/link_transfer [--scenario hil/scenarios/D.toml] [--quick] [--only NAME] [--seeds N]
// Prints per case: seconds, throughput against the line rate (pty), pack
// bytes sent / pack bytes, chunks retransmitted, and the ratio to the
// fault-free time of the same transport. UDP cases (under a second each,
// CPU-bound) are the median of 3 runs.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "link.hpp"
#include "transport.hpp"

using namespace sarrt_hil;

namespace {

constexpr std::size_t kCap = 4u << 20;
std::uint64_t g_p1[kCap / 8], g_p2[kCap / 8];
std::uint32_t g_bits[chunk_bitmap_words(kCap)];

// Delivers each write after a fixed latency (a thread per direction).
class DelayedStream final : public ByteStream {
 public:
  DelayedStream(ByteStream& inner, std::uint32_t ms) : in_(inner), ms_(ms), th_([this] { run(); }) {}
  ~DelayedStream() {
    {
      std::lock_guard<std::mutex> lk(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    th_.join();
  }
  std::int32_t read(std::uint8_t* d, std::int32_t m, std::uint32_t t) noexcept override { return in_.read(d, m, t); }
  std::int32_t write(const std::uint8_t* s, std::int32_t n) noexcept override {
    {
      std::lock_guard<std::mutex> lk(mu_);
      q_.push_back({std::chrono::steady_clock::now() + std::chrono::milliseconds(ms_), std::vector<std::uint8_t>(s, s + n)});
    }
    cv_.notify_all();
    return n;
  }
  std::uint64_t now_ms() noexcept override { return in_.now_ms(); }

 private:
  struct Item {
    std::chrono::steady_clock::time_point due;
    std::vector<std::uint8_t> b;
  };
  void run() {
    std::unique_lock<std::mutex> lk(mu_);
    for (;;) {
      cv_.wait(lk, [&] { return stop_ || !q_.empty(); });
      if (stop_) return;
      Item it = std::move(q_.front());
      q_.pop_front();
      lk.unlock();
      std::this_thread::sleep_until(it.due);
      in_.write(it.b.data(), static_cast<std::int32_t>(it.b.size()));
      lk.lock();
    }
  }
  ByteStream& in_;
  std::uint32_t ms_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Item> q_;
  bool stop_ = false;
  std::thread th_;
};

struct Case {
  std::string transport;  // "pty:BAUD" or "udp"
  std::uint32_t baud = 0;
  FaultSpec f;
  const char* what;
};

struct Result {
  double s = 0, sent_ratio = 0;
  std::uint32_t retx = 0;
};

Result run_case(const Case& c, const sarrt_host::PackBytes& pack, int port) {
  std::unique_ptr<HostStream> h, n;
  if (c.transport == "pty") {
    const std::string link = "/tmp/bench_link_pty_" + std::to_string(port);
    h = open_transport("ptymaster:" + link + ":" + std::to_string(c.baud));
    n = open_transport("pty:" + link + ":" + std::to_string(c.baud));
  } else {
    n = open_transport("udpin:127.0.0.1:" + std::to_string(port));
    h = open_transport("udp:127.0.0.1:" + std::to_string(port));
  }
  const std::uint32_t lat = c.transport == "udp" ? 5 : 0;
  FaultSpec g = c.f;
  g.seed = c.f.seed + 100;
  FaultyStream hf(*h, c.f), nf(*n, g);
  DelayedStream hd(hf, lat), nd(nf, lat);
  ByteStream& hs = lat ? static_cast<ByteStream&>(hd) : hf;
  ByteStream& ns = lat ? static_cast<ByteStream&>(nd) : nf;
  static sarrt::Workspace ws;
  std::atomic<bool> stop{false};
  struct Stopper final : public ByteStream {
    ByteStream& in;
    std::atomic<bool>& stop;
    Stopper(ByteStream& i, std::atomic<bool>& s) : in(i), stop(s) {}
    std::int32_t read(std::uint8_t* d, std::int32_t m, std::uint32_t t) noexcept override {
      return stop.load() ? -1 : in.read(d, m, t);
    }
    std::int32_t write(const std::uint8_t* s, std::int32_t k) noexcept override { return in.write(s, k); }
    std::uint64_t now_ms() noexcept override { return in.now_ms(); }
  } node_io(ns, stop);
  std::thread node([&] {
    NodeBuffers nb{&ws, g_p1, kCap, 0, nullptr, g_p2, g_bits};
    run_node(node_io, nb, nullptr, nullptr, 1000);
  });
  NodeRunConfig cfg{sarrt::Strategy::kGreedy, 1, 100, 0};
  LinkOptions lo;
  lo.give_up_ms = 120000;
  const auto t0 = std::chrono::steady_clock::now();
  Result r;
  try {
    LinkBrain b(hs, pack, cfg, lo);
    r.s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.sent_ratio = static_cast<double>(b.stats.pack_bytes_sent) / static_cast<double>(pack.size);
    r.retx = b.stats.chunks_retransmitted;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", c.what, e.what());
    r.s = -1;
  }
  stop.store(true);
  node.join();
  return r;
}

}  // namespace

// --missions N: N short scenario D missions (replicates 0..N-1, 15
// decisions) through the node loop over an in-memory link with faults both
// ways (5 % loss, 2 % corruption, 1 % truncation, 5 % duplication, 2 %
// reordering, outages of 30 frames): faults injected, missions completed,
// observations lost (the node applied fewer than the harness sent, or a
// decision differs from the in-process run's).
int fault_campaign(const ScenarioSetup& s, int missions) {
  std::uint64_t faults = 0;
  int completed = 0, lost = 0, differing = 0, sent = 0;
  for (int m = 0; m < missions; ++m) {
    const World w = draw_world(s, 1000003ull * static_cast<std::uint64_t>(m + 1) + 17);
    RunConfig rc;
    rc.strategy = HilStrategy::kMctsJump;
    rc.seed = static_cast<std::uint64_t>(m + 1);
    rc.plan_iters = 300;
    rc.update_iters = 3;
    rc.max_decisions = 15;
    InProcessBrain ref(s.pack, node_config(rc));
    const RunResult r0 = run_search(s, w, ref, rc);
    FaultSpec f;
    f.drop = 0.05, f.corrupt = 0.02, f.truncate = 0.01, f.duplicate = 0.05, f.reorder = 0.02, f.outage = 0.002;
    f.outage_frames = 30;
    f.seed = static_cast<std::uint64_t>(m + 1);
    FaultSpec g = f;
    g.seed += 1000;
    auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
    MemStream he(b, a), ne(a, b);
    FaultyStream ht(he, f), nt(ne, g);
    static sarrt::Workspace ws;
    std::memcpy(g_p1, s.pack.data(), s.pack.size);
    NodeStats st{};
    std::thread node([&] {
      NodeBuffers nb{&ws, g_p1, kCap, s.pack.size, nullptr, g_p2, g_bits};
      run_node(nt, nb, nullptr, &st, 50);
    });
    int this_mission = -1;
    try {
      LinkBrain link(ht, s.pack, node_config(rc), 60, 60000);
      const RunResult r1 = run_search(s, w, link, rc);
      ++completed;
      this_mission = static_cast<int>(r1.decisions.size());
      sent += this_mission;
      if (r1.decisions.size() != r0.decisions.size()) ++differing;
      for (size_t k = 0; k < std::min(r0.decisions.size(), r1.decisions.size()); ++k)
        if (r0.decisions[k].cell != r1.decisions[k].cell) {
          ++differing;
          break;
        }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mission %d: %s\n", m, e.what());
    }
    he.close();
    node.join();
    faults += ht.faults + nt.faults;
    // Exactly once: one application per decision the harness got.
    if (st.observations_applied != static_cast<std::uint32_t>(this_mission)) ++lost;
  }
  std::printf("fault campaign: %d missions, %llu faults injected, %d completed, %d observations applied in all, "
              "%d missions with a lost or doubled observation, %d with a decision differing from the in-process run\n",
              missions, static_cast<unsigned long long>(faults), completed, sent, lost, differing);
  return completed == missions && lost == 0 && differing == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  std::string scenario = SARRT_HIL_SOURCE_DIR "/hil/scenarios/D.toml";
  bool quick = false;
  int missions = 0, seeds = 1;
  std::string only;  // run only the cases whose name contains this (the fault-free case of its transport too)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scenario") == 0 && i + 1 < argc) scenario = argv[++i];
    else if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[i], "--missions") == 0 && i + 1 < argc) missions = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) only = argv[++i];
    else if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::max(1, std::atoi(argv[++i]));
  }
  const ScenarioSetup s = setup_scenario(load_scenario(scenario));
  if (missions > 0) return fault_campaign(s, missions);
  std::printf("pack %zu bytes (%s)\n", static_cast<std::size_t>(s.pack.size), scenario.c_str());
  auto spec = [](double drop, double dup, double reorder) {
    FaultSpec f;
    f.drop = drop, f.duplicate = dup, f.reorder = reorder, f.seed = 7;
    return f;
  };
  std::vector<Case> cases = {
      {"pty", 921600, spec(0, 0, 0), "pty 921600, no faults"},
      {"pty", 921600, spec(0.01, 0, 0), "pty 921600, 1% loss"},
      {"pty", 921600, spec(0.05, 0, 0), "pty 921600, 5% loss"},
      {"pty", 921600, spec(0, 0.01, 0), "pty 921600, 1% duplication"},
      {"pty", 921600, spec(0, 0, 0.01), "pty 921600, 1% reordering"},
      {"udp", 0, spec(0, 0, 0), "udp 5 ms, no faults"},
      {"udp", 0, spec(0.01, 0, 0), "udp 5 ms, 1% loss"},
      {"udp", 0, spec(0.05, 0, 0), "udp 5 ms, 5% loss"},
      {"udp", 0, spec(0, 0.01, 0), "udp 5 ms, 1% duplication"},
      {"udp", 0, spec(0, 0, 0.01), "udp 5 ms, 1% reordering"},
  };
  if (!quick) cases.push_back({"pty", 115200, spec(0, 0, 0), "pty 115200, no faults"});
  // --seeds N: each faulty case N times with fault seeds 7, 8, ...
  std::vector<Case> all;
  for (const Case& c : cases) {
    const bool nofault = c.f.drop == 0 && c.f.duplicate == 0 && c.f.reorder == 0;
    if (!only.empty() && std::string(c.what).find(only) == std::string::npos &&
        !(nofault && c.baud != 115200 && std::string(c.what).compare(0, 3, only, 0, 3) == 0))
      continue;
    for (int k = 0; k < (nofault ? 1 : seeds); ++k) {
      Case d = c;
      d.f.seed = c.f.seed + static_cast<std::uint64_t>(k);
      all.push_back(d);
    }
  }
  cases = all;
  double base_pty = 0, base_udp = 0;
  int port = 14700;
  std::printf("%-28s %8s %10s %8s %8s %10s\n", "case", "s", "line rate", "sent/pk", "retx", "x no-fault");
  for (const Case& c : cases) {
    // UDP cases take under a second and are CPU-bound on a loaded machine:
    // the median of 3 runs (time, and the bytes of that run).
    std::vector<Result> rs;
    for (int k = 0; k < (c.transport == "udp" ? 3 : 1); ++k) rs.push_back(run_case(c, s.pack, port++));
    std::sort(rs.begin(), rs.end(), [](const Result& x, const Result& y) { return x.s < y.s; });
    const Result r = rs[rs.size() / 2];
    const bool nofault = c.f.drop == 0 && c.f.duplicate == 0 && c.f.reorder == 0;
    double& base = c.transport == "pty" ? base_pty : base_udp;
    if (nofault && c.baud != 115200) base = r.s;
    const double rate = c.baud > 0 && r.s > 0 ? static_cast<double>(s.pack.size) / r.s / (c.baud / 10.0) : 0;
    std::printf("%-28s %8.2f %9.1f%% %8.3f %8u %10.2f%s\n", c.what, r.s, 100 * rate, r.sent_ratio, r.retx,
                base > 0 && c.baud != 115200 ? r.s / base : 0.0,
                seeds > 1 && !nofault ? (" seed " + std::to_string(c.f.seed)).c_str() : "");
    std::fflush(stdout);
  }
  return 0;
}
