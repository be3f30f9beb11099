// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// node_posix.cpp: sar-node for a Linux target (aarch64 companion computer;
// also built natively by targets/host): the device node loop of
// hil/device/node.hpp over stdin/stdout, with nothing but rt, hil/device and
// POSIX (no host libraries: the pack comes over the link, or from a file).
//   sar-node [--pack FILE]   MAVLink v2 on stdin/stdout; SAR_NODE_STATS=1: counters on stderr
// The host's hil/cli/sar-node.cpp does the same over hil/src/transport.hpp's streams.
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "node.hpp"

namespace {

constexpr std::size_t kPackCap = 8u << 20;  // up to 8 MiB packs
std::uint64_t g_pack[kPackCap / 8];
std::uint64_t g_pack2[kPackCap / 8];  // a new pack is received here while a mission runs on g_pack
std::uint32_t g_bits[sarrt_hil::chunk_bitmap_words(kPackCap)];
sarrt::Workspace g_ws;

std::uint64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}
std::uint64_t clock_ns(void*) { return mono_ns(); }

class StdioStream final : public sarrt_hil::ByteStream {
 public:
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout_ms));
    if (r < 0) return errno == EINTR ? 0 : -1;
    if (r == 0) return 0;
    const ssize_t n = ::read(STDIN_FILENO, dst, static_cast<size_t>(max));
    if (n < 0) return errno == EINTR || errno == EAGAIN ? 0 : -1;
    return n == 0 ? -1 : static_cast<std::int32_t>(n);  // 0: EOF
  }
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override {
    std::int32_t done = 0;
    while (done < n) {
      const ssize_t k = ::write(STDOUT_FILENO, src + done, static_cast<size_t>(n - done));
      if (k < 0) {
        if (errno == EINTR) continue;
        return -1;
      }
      done += static_cast<std::int32_t>(k);
    }
    return n;
  }
  std::uint64_t now_ms() noexcept override { return mono_ns() / 1000000ull; }
};

}  // namespace

int main(int argc, char** argv) {
  std::size_t preloaded = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--pack") == 0 && i + 1 < argc) {
      std::FILE* f = std::fopen(argv[++i], "rb");
      if (f == nullptr) {
        std::fprintf(stderr, "sar-node: cannot read %s\n", argv[i]);
        return 1;
      }
      preloaded = std::fread(g_pack, 1, kPackCap, f);
      std::fclose(f);
    } else {
      std::fprintf(stderr, "usage: sar-node [--pack FILE]  (MAVLink v2 on stdin/stdout)\n");
      return 2;
    }
  }
  StdioStream io;
  sarrt_hil::NodeBuffers buf{&g_ws, g_pack, kPackCap, preloaded, nullptr, g_pack2, g_bits};
  sarrt::Clock clock{clock_ns, nullptr};
  sarrt_hil::NodeStats st{};
  const int rc = sarrt_hil::run_node(io, buf, &clock, &st);
  if (std::getenv("SAR_NODE_STATS") != nullptr)
    std::fprintf(stderr,
                 "sar-node: frames in %u out %u, crc errors %u, seq gaps %u, observations %u, duplicates %u, "
                 "chunks %u, mean decision %.1f ms\n",
                 st.frames_in, st.frames_out, st.crc_errors, st.seq_gaps, st.observations_applied, st.duplicates,
                 st.chunks, st.observations_applied ? static_cast<double>(st.decide_us_total) / 1000.0 / st.observations_applied : 0.0);
  return rc;
}
