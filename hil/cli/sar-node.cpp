// sar-node: the runtime as a separate process, talking MAVLink v2 over
// stdin/stdout (hil/device/node.hpp). The node loop is the device code; this
// file only supplies the byte stream, a clock and static memory.
//   sar-node [--pack FILE]   (--pack: preload; the harness then skips the transfer)
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "link.hpp"
#include "node.hpp"

namespace {
constexpr std::size_t kPackCap = 8u << 20;  // host: up to 8 MiB packs
std::uint64_t g_pack[kPackCap / 8];
sarrt::Workspace g_ws;
std::uint64_t now_ns(void*) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}
}  // namespace

int main(int argc, char** argv) {
  std::size_t preloaded = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--pack") == 0 && i + 1 < argc) {
      std::ifstream f(argv[++i], std::ios::binary);
      if (!f) {
        std::fprintf(stderr, "sar-node: cannot read %s\n", argv[i]);
        return 1;
      }
      f.read(reinterpret_cast<char*>(g_pack), kPackCap);
      preloaded = static_cast<std::size_t>(f.gcount());
    } else {
      std::fprintf(stderr, "usage: sar-node [--pack FILE]  (MAVLink v2 on stdin/stdout)\n");
      return 2;
    }
  }
  sarrt_hil::FdStream io(STDIN_FILENO, STDOUT_FILENO);
  sarrt_hil::NodeBuffers buf{&g_ws, g_pack, kPackCap, preloaded};
  sarrt::Clock clock{now_ns, nullptr};
  sarrt_hil::NodeStats st{};
  const int rc = sarrt_hil::run_node(io, buf, &clock, &st);
  if (std::getenv("SAR_NODE_STATS") != nullptr)
    std::fprintf(stderr,
                 "sar-node: frames in %u out %u, crc errors %u, seq gaps %u, observations %u, duplicates %u, "
                 "out of order %u, chunks %u, mean decision %.1f ms\n",
                 st.frames_in, st.frames_out, st.crc_errors, st.seq_gaps, st.observations_applied, st.duplicates,
                 st.out_of_order, st.chunks,
                 st.observations_applied ? st.decide_us_total / 1000.0 / st.observations_applied : 0.0);
  return rc;
}
