// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/src/link.hpp: the harness side of the link (host only): byte streams
// over file descriptors and in memory, fault injection, the node process,
// and LinkBrain (pack transfer and stop-and-wait observations with
// retransmission; see device/node.hpp for the protocol).
#pragma once
#include <atomic>
#include <condition_variable>
#include <functional>
#include <limits>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "harness.hpp"
#include "node.hpp"
#include "transport.hpp"

namespace sarrt_hil {

std::uint64_t steady_ms();

/// One direction of an in-memory channel (thread-safe byte queue).
struct MemQueue {
  std::mutex mu;
  std::condition_variable cv;
  std::deque<std::uint8_t> q;
  bool closed = false;
};

/// An endpoint of an in-memory duplex channel (tests).
class MemStream final : public ByteStream {
 public:
  MemStream(std::shared_ptr<MemQueue> in, std::shared_ptr<MemQueue> out) : in_(std::move(in)), out_(std::move(out)) {}
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override;
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override;
  std::uint64_t now_ms() noexcept override { return steady_ms(); }
  void close();

 private:
  std::shared_ptr<MemQueue> in_, out_;
};

/// Faults applied per write() call (= per frame): drop, corrupt one byte,
/// truncate, duplicate, hold back and deliver after the next frame
/// (reorder), and outages (every frame dropped for a number of writes).
struct FaultSpec {
  double drop = 0, corrupt = 0, truncate = 0, duplicate = 0, reorder = 0;
  double outage = 0;          ///< probability per write of starting an outage
  int outage_frames = 20;     ///< frames lost per outage
  std::uint64_t seed = 1;
};

class FaultyStream final : public ByteStream {
 public:
  FaultyStream(ByteStream& inner, const FaultSpec& f) : in_(inner), f_(f), rng_(f.seed) {}
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override {
    return in_.read(dst, max, timeout_ms);
  }
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override;
  std::uint64_t now_ms() noexcept override { return in_.now_ms(); }
  std::uint64_t faults = 0;

 private:
  ByteStream& in_;
  FaultSpec f_;
  std::mt19937_64 rng_;
  std::vector<std::uint8_t> held_;
  int outage_left_ = 0;
};

/// sar-node as a child process over stdin/stdout pipes.
class NodeProcess {
 public:
  /// Starts `exe` (a path, or a name looked up in PATH) with `args`. Throws
  /// on failure. The destructor closes the pipes, waits up to 1 s for the
  /// child to exit, then sends SIGTERM (an emulator does not see EOF).
  NodeProcess(const std::string& exe, const std::vector<std::string>& args);
  ~NodeProcess();  ///< closes the pipes and waits for the child
  ByteStream& stream() { return *stream_; }
  int pid() const { return pid_; }

 private:
  int pid_ = -1, to_child_ = -1, from_child_ = -1;
  std::unique_ptr<HostStream> stream_;  ///< over the two pipes (transport.hpp)
};

/// The path of sar-node next to the running executable (or $SAR_NODE).
std::string default_node_path();

/// Splits a command line like a shell (quotes, backslashes; transport.hpp shell_split),
/// e.g. "qemu-aarch64 -L /usr/aarch64-linux-gnu 'build dir/sar-node'".
std::vector<std::string> split_command(const std::string& cmd);

struct LinkStats {
  std::uint32_t frames_out = 0, frames_in = 0, retransmissions = 0, stale = 0;
  // Pack transfer.
  std::uint32_t chunks_sent = 0, chunks_retransmitted = 0, acks = 0, stale_acks = 0;
  std::uint64_t bytes_out = 0, pack_bytes_sent = 0;
  double srtt_ms = 0, rto_ms = 0;
  // Frames dropped: another system/component, or addressed elsewhere (misaddressed).
  std::uint32_t foreign = 0, misaddressed = 0;
  // The node's SET_POSITION_TARGET_LOCAL_NED: addressed to this harness (the
  // autopilot it emulates) or elsewhere (the node's --autopilot-compid / --sysid differ).
  std::uint32_t setpoints_to_us = 0, setpoints_elsewhere = 0;
  float last_setpoint_x = 0, last_setpoint_y = 0;  ///< of the last one addressed here (local NED, m)
  std::uint32_t resumed_from_chunk = 0;
  // The node's heartbeats while the harness waited for decisions (the node
  // heartbeats independently of update/plan: docs/link-protocol.md).
  std::uint32_t node_heartbeats = 0;      ///< heard during exchanges
  double max_heartbeat_gap_ms = 0;        ///< longest gap between two of them within one exchange
  double longest_wait_ms = 0;             ///< the longest exchange (observation sent -> its decision)
  std::uint32_t heartbeats_in_longest_wait = 0;
  std::uint32_t node_resets_seen = 0;     ///< MAV_STATE_BOOT heartbeat runs (a restart replaying its journal) during exchanges
  /// After each of them: the observations the node said it holds (custom_mode
  /// of its first MAV_STATE_ACTIVE heartbeat).
  std::vector<std::uint32_t> held_after_resets;
};

/// Identity and timers of the harness side.
struct LinkOptions {
  std::uint8_t sysid = 1;                       ///< the harness emulates the vehicle's autopilot
  std::uint8_t compid = kCompAutopilot1;
  std::uint8_t node_sysid = 1;                  ///< the node: onboard computer of the same system
  std::uint8_t node_compid = kCompOnboardComputer;
  std::uint32_t retry_ms = 200;                 ///< observation retransmission timer (ms of silence); initial RTO
  std::uint32_t give_up_ms = 60000;             ///< no progress for this long: a call throws
  std::uint32_t window = 64;                    ///< pack chunks in flight
  std::uint32_t heartbeat_ms = 1000;            ///< HEARTBEAT (MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4)
  /// The emulated vehicle's local (EKF) origin, published as GPS_GLOBAL_ORIGIN
  /// with each heartbeat (as PX4 does on request); NaN: none (the node then
  /// takes the lattice's south-west corner as the local origin).
  double origin_lat = std::numeric_limits<double>::quiet_NaN(), origin_lon = std::numeric_limits<double>::quiet_NaN();
};

/// The identity of a harness that emulates the autopilot (sysid, compid):
/// the node is the onboard computer (compid 191) of the same system
/// (docs/link-protocol.md, "Identity": the pairing rule).
LinkOptions link_identity(LinkOptions o, int sysid, int compid);
/// sar-node options that pair a node with o's harness: --sysid (the harness's
/// system), --compid, --autopilot-compid (the harness), --peer-sysid /
/// --peer-compid (commands only from the harness). Empty for the default ids
/// (1/1 and 1/191: a node with no options, e.g. a target build, pairs already).
std::vector<std::string> node_identity_args(const LinkOptions& o);

/// Harness side of the protocol over a stream.
class LinkBrain final : public Brain {
 public:
  /// Sends the pack (or only its size+CRC if the node preloaded it) and
  /// waits until the node is ready. retry_ms: retransmission timer;
  /// give_up_ms: total silence after which a call throws.
  LinkBrain(ByteStream& io, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg, std::uint32_t retry_ms = 200,
            std::uint32_t give_up_ms = 60000);
  LinkBrain(ByteStream& io, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg, const LinkOptions& opt);
  SarDecision exchange(const SarObservation& obs) override;
  LinkStats stats;
  std::uint32_t crc_errors() const { return dec_.crc_errors; }
  const Decoder& decoder() const { return dec_; }
  /// Observations the node said it holds when the session became ready.
  std::uint32_t node_observations() const { return node_observations_; }

 private:
  void transfer(const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg);
  std::uint8_t node_state_ = 0;  ///< system_status of the node's last heartbeat
  void send(std::uint32_t msgid, const std::uint8_t* payload);
  bool wait_frame(Frame* f, std::uint32_t timeout_ms);
  void maybe_heartbeat();
  ByteStream& io_;
  LinkOptions opt_;
  Decoder dec_;
  std::uint8_t seq_ = 0;
  std::vector<std::uint8_t> pending_;
  const sarrt::MissionInfo* mission_ = nullptr;
  std::unique_ptr<sarrt::PackScratch> scratch_;
  sarrt::PackView view_{};
  std::uint64_t last_hb_ms_ = 0;
  LocalFrame frame_{};  ///< lattice -> the emulated vehicle's local NED (LOCAL_POSITION_NED)
  std::uint32_t node_observations_ = 0;
  int other_node_sys_ = -1, other_node_comp_ = -1;  ///< an onboard controller heard at other ids (for the error)
};

/// A node process and the stream to it over a transport kind: "pipe" (its
/// stdin/stdout), "udp" or "tcp" (loopback, the node listens on `port`),
/// "pty:BAUD" (a pty pair at BAUD emulated). For sar-experiment --link-transport.
struct NodeConnection {
  std::unique_ptr<HostStream> io;       ///< null for "pipe"
  std::unique_ptr<NodeProcess> proc;
  ByteStream& stream() { return io ? static_cast<ByteStream&>(*io) : proc->stream(); }
};
NodeConnection connect_node(const std::vector<std::string>& node_argv, const std::string& kind, int port);

/// A LinkBrain that survives the node's death: when the stream closes it
/// starts the node again (start()), opens a new session with the same BEGIN
/// (a node with a journal answers "ready, holding k observations" without a
/// new transfer) and resends the observation. Throws after max_restarts.
class RestartingLinkBrain final : public Brain {
 public:
  using Start = std::function<std::unique_ptr<NodeProcess>()>;
  RestartingLinkBrain(Start start, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg, const LinkOptions& opt,
                      int max_restarts = 100);
  SarDecision exchange(const SarObservation& obs) override;
  int pid() const { return pid_.load(); }
  int restarts = 0;
  std::uint32_t pack_chunks_sent = 0;   ///< over all sessions (0 after the first: resumed without the pack)
  std::vector<std::uint32_t> held_at_restart;  ///< observations the node held after each restart
  std::function<void(std::uint32_t obs_id, int pid)> before_exchange;  ///< test hook

 private:
  void connect();
  Start start_;
  const sarrt_host::PackBytes& pack_;
  NodeRunConfig cfg_;
  LinkOptions opt_;
  int max_restarts_;
  std::unique_ptr<NodeProcess> proc_;
  std::unique_ptr<LinkBrain> link_;
  std::atomic<int> pid_{-1};
};

}  // namespace sarrt_hil
