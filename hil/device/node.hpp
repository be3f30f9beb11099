// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/device/node.hpp: the on-board side of the HIL link, reusable on any
// target: NodeCore (observation -> update -> plan, exactly once per
// observation id) and run_node (the main loop over an abstract byte stream).
//
// Device rules: no heap, no exceptions, no RTTI (virtual calls only); the
// Workspace and the pack buffer are the caller's (static storage on a
// target). Everything is noexcept and does not allocate.
//
// Protocol (hil/README.md has the full table):
//   harness -> node  SAR_PACK_BEGIN (size, crc32, options), SAR_PACK_CHUNK*
//   node -> harness  SAR_PACK_ACK (bytes received in order; state 1 = ready)
//   harness -> node  SAR_OBSERVATION obs_id = 0 (start), then 1, 2, ... with
//                    LOCAL_POSITION_NED (telemetry)
//   node -> harness  SAR_DECISION (answers obs_id) + SET_POSITION_TARGET_LOCAL_NED
// Exactly once: the node applies obs_id only if it is the next one; the one
// just applied (a duplicate or a retransmission after a lost decision) is
// answered with the stored decision and not applied again; any other id is
// dropped. The harness resends until the decision for its id arrives, so a
// lost frame in either direction, or an outage of any length, loses nothing.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "geo.hpp"
#include "journal.hpp"
#include "mavlink.hpp"
#include "sarrt/rt.hpp"

namespace sarrt_hil {

/// Abstract byte stream (pipe, pty, UART, UDP, in-memory test channel).
class ByteStream {
 public:
  /// Reads up to max bytes, waiting at most timeout_ms. Returns the number
  /// of bytes (> 0), 0 on timeout, < 0 if the stream is closed.
  virtual std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept = 0;
  /// Writes n bytes (one call per frame). Returns n, or < 0 if closed.
  virtual std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept = 0;
  /// Monotonic milliseconds (heartbeats, retransmission timers).
  virtual std::uint64_t now_ms() noexcept = 0;

 protected:
  ~ByteStream() = default;
};

/// Serialises whole frames on a stream written from two contexts (the node
/// loop and a heartbeat timer: a mutex on a host, masked interrupts on a
/// microcontroller).
class FrameLock {
 public:
  virtual void lock() noexcept = 0;
  virtual void unlock() noexcept = 0;

 protected:
  ~FrameLock() = default;
};

/// The node's configuration: identity and the limits that bound every
/// number from the link (hil/README.md, "Limits").
struct NodeConfig {
  std::uint8_t sysid = 1;                       ///< the vehicle's system
  std::uint8_t compid = kCompOnboardComputer;   ///< MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t autopilot_compid = kCompAutopilot1;  ///< setpoints go to (sysid, this); its GPS_GLOBAL_ORIGIN only
  /// SAR_* commands (BEGIN, CHUNK, OBSERVATION) are taken only from this
  /// sender (0: any system / component); others are counted `foreign`.
  std::uint8_t peer_sysid = 0, peer_compid = 0;
  std::int64_t max_plan_iters = 1000000;        ///< a BEGIN asking more is refused (kInvalidArgument)
  std::int64_t max_update_iters = 100;          ///< factorizations per part per update, same rule
  std::uint32_t decision_deadline_ms = 10000;   ///< update + plan end by this (needs a clock); 0: none
  std::uint32_t heartbeat_ms = 1000;            ///< HEARTBEAT period of the loop (0: a timer sends them)
  std::uint32_t setpoint_ms = 250;              ///< setpoint stream period while a move is active (4 Hz)
  float altitude_m = 50.0f;                     ///< flight altitude above the local origin
};

/// The transmit side of a node: numbers (seq) and writes whole frames under
/// the lock, so a heartbeat timer and the loop can share it. The loop
/// publishes what the heartbeat reports (observations held, state).
class NodeLink {
 public:
  NodeLink(ByteStream& io, const NodeConfig& cfg, FrameLock* lock = nullptr) noexcept
      : io_(io), cfg_(cfg), lock_(lock) {}
  /// Encodes and writes one frame from (cfg.sysid, cfg.compid). False if the stream is closed.
  bool send(std::uint32_t msgid, const std::uint8_t* payload) noexcept;
  /// One HEARTBEAT: MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID,
  /// custom_mode = observations held, system_status 4 (active) when a
  /// mission is ready, 1 (boot) while it recovers and replays its journal,
  /// else 3 (standby). Safe from a timer (under the lock).
  bool heartbeat() noexcept;
  ByteStream& io() noexcept { return io_; }
  const NodeConfig& config() const noexcept { return cfg_; }
  /// Low 32 bits of now_ms() at the last write (compare modulo 2^32).
  std::uint32_t last_tx_ms() const noexcept { return last_tx_ms_.load(std::memory_order_relaxed); }
  std::uint32_t frames_out() const noexcept { return frames_out_.load(std::memory_order_relaxed); }
  std::atomic<std::uint32_t> held{0};   ///< published by the loop
  std::atomic<std::uint8_t> ready{0};   ///< published by the loop: 0 no mission, 1 ready, 2 replaying

 private:
  ByteStream& io_;
  NodeConfig cfg_;
  FrameLock* lock_;
  std::uint8_t seq_ = 0;
  std::atomic<std::uint32_t> last_tx_ms_{0};
  std::atomic<std::uint32_t> frames_out_{0};
};

/// How the node runs the search (from SAR_PACK_BEGIN).
struct NodeRunConfig {
  sarrt::Strategy strategy;
  std::uint64_t seed;
  std::int64_t plan_iters;    ///< MCTS iterations per decision (> 0)
  std::int64_t update_iters;  ///< factorizations per part per update; 0: no posterior update (lawnmower)
  /// Planner options instead of the strategy's defaults (in-process only,
  /// e.g. the paper's MCTSJump); null: default_mcts[_jump]_options().
  const sarrt::PlannerOptions* planner = nullptr;
  /// sarrt::Options::posterior_draw_hold (0: plan on the belief map).
  std::int32_t posterior_draw_hold = 0;
  double posterior_draw_shrink = 0.0;  ///< sarrt::Options::posterior_draw_shrink
  std::int32_t knowledge_gradient = 0;  ///< sarrt::Options::knowledge_gradient (0: greedy's own rate)
};

/// Observation -> decision, exactly once per id. Shared by the in-process
/// mode and run_node, so both give identical decisions for the same inputs.
class NodeCore {
 public:
  enum class Apply : std::uint8_t { kApplied, kDuplicate, kOutOfOrder, kNotReady };

  /// Initializes the runtime on the pack (kept by reference: must outlive
  /// the core). Refuses (kInvalidArgument) options beyond the limits (plan
  /// iterations in [1, max_plan_iters], update iterations in [0,
  /// max_update_iters], a known strategy). On any failure the core and the
  /// workspace keep their previous mission (init leaves ws unchanged).
  sarrt::Status start(sarrt::Workspace* ws, const void* pack, std::size_t len, const NodeRunConfig& cfg,
                      const NodeConfig& limits = NodeConfig{}) noexcept;
  /// The same on caller-provided memory regions (rt.hpp `Memory`, e.g. the
  /// pieces placed in the H743's RAM blocks): the workspace is the state
  /// region that init names. Same refusals; on failure the previous mission
  /// goes on (init leaves the regions' state as it was).
  sarrt::Status start(const sarrt::Memory& mem, const void* pack, std::size_t len, const NodeRunConfig& cfg,
                      const NodeConfig& limits = NodeConfig{}) noexcept;
  /// Applies obs if obs.obs_id is the next id (observe or move_to, update,
  /// plan) and writes the decision; answers the last applied id with the
  /// stored decision (kDuplicate); drops anything else. clock (may be null)
  /// times the step (decide_us) and, with a decision deadline configured,
  /// bounds update + plan. Time: one update + one plan, each within budget.
  Apply apply(const SarObservation& obs, const sarrt::Clock* clock, SarDecision* out) noexcept;
  /// Stops the mission (no more observations until the next start).
  void stop() noexcept { ready_ = false; }

  bool ready() const noexcept { return ready_; }
  std::uint32_t next_id() const noexcept { return next_id_; }
  const sarrt::Plan& last_plan() const noexcept { return plan_; }
  sarrt::Workspace* workspace() const noexcept { return ws_; }
  const void* pack() const noexcept { return pack_; }

 private:
  sarrt::Status start_on(sarrt::Workspace* ws, const sarrt::Memory* mem, const void* pack, std::size_t len,
                         const NodeRunConfig& cfg, const NodeConfig& limits) noexcept;
  sarrt::Workspace* ws_ = nullptr;
  const void* pack_ = nullptr;
  NodeRunConfig cfg_{};
  std::uint64_t deadline_ns_ = 0;
  bool ready_ = false;
  std::uint32_t next_id_ = 0;
  SarDecision last_{};
  sarrt::Plan plan_{};
};

/// Memory of the node loop (caller-owned).
struct NodeBuffers {
  sarrt::Workspace* ws;
  std::uint64_t* pack_buf;     ///< 8-byte aligned pack storage (null with rom_pack)
  std::size_t pack_cap;        ///< bytes of each pack buffer
  std::size_t preloaded_len;   ///< > 0: a pack already in pack_buf (file, flash); a BEGIN with its size+CRC skips the transfer
  /// Non-null: a read-only pack of preloaded_len bytes used in place (flash on
  /// a microcontroller; 8-byte aligned) instead of pack_buf. The node never
  /// downloads then: a BEGIN of any other pack is refused (kCapacity).
  const void* rom_pack = nullptr;
  /// Second pack buffer (pack_cap bytes): a new pack is received here while a
  /// mission runs on the other, and switched in only after its CRC and init
  /// succeeded. Null: a new pack is refused (kCapacity) while a mission is active.
  std::uint64_t* pack_buf2 = nullptr;
  /// Received-chunk bitmap for the sliding window: ceil(pack_cap / 240 / 32)
  /// words. Null: chunks are accepted in order only.
  std::uint32_t* chunk_bits = nullptr;
  /// Non-null: the crash-safe journal (journal.hpp). At start the node
  /// recovers it and, if the preloaded / flash pack has the journal's session
  /// CRC, replays it; every new mission and accepted observation is appended
  /// before the node answers.
  Journal* journal = nullptr;
  /// Called when a transferred pack has been switched in (the host stores it
  /// next to the journal, so a restarted node has it without a new transfer).
  void (*on_pack_ready)(void* ctx, const void* pack, std::size_t len) = nullptr;
  void* ctx = nullptr;
  /// Non-null: the runtime's memory as regions (NodeCore::start(const
  /// Memory&, ...)); `ws` is then unused (may be null).
  const sarrt::Memory* mem = nullptr;
};

/// Words of NodeBuffers::chunk_bits for packs of cap bytes.
constexpr std::size_t chunk_bitmap_words(std::size_t cap) noexcept {
  return (cap + kChunkData - 1) / kChunkData / 32 + 1;
}

/// Counters of the node loop.
struct NodeStats {
  std::uint32_t frames_in, frames_out, crc_errors, seq_gaps;
  std::uint32_t observations_applied, duplicates, out_of_order, chunks;
  std::uint32_t v1_dropped, signed_dropped, unknown_dropped, misaddressed;
  std::uint32_t chunks_duplicate, chunks_stale, packs_refused, packs_switched;
  std::uint32_t replayed, journal_dropped_bytes, journal_errors;
  std::uint32_t foreign;  ///< commands not from cfg's peer, GPS_GLOBAL_ORIGIN not from its autopilot: ignored
  std::uint64_t decide_us_total;
};

/// The node's main loop: receives the pack (or takes the preloaded one),
/// then answers observations until the stream closes. Sends HEARTBEAT every
/// cfg.heartbeat_ms (if > 0; otherwise the caller's timer calls
/// link.heartbeat()) and streams the setpoint of the current move every
/// cfg.setpoint_ms. Returns 0 when the stream closed (EOF or a write error).
/// clock may be null (decide_us = 0, no deadline).
std::int32_t run_node(NodeLink& link, NodeBuffers& buf, const sarrt::Clock* clock, NodeStats* stats) noexcept;
/// Convenience: a NodeLink with the default configuration and heartbeat_ms.
std::int32_t run_node(ByteStream& io, NodeBuffers& buf, const sarrt::Clock* clock, NodeStats* stats,
                      std::uint32_t heartbeat_ms = 1000) noexcept;

/// Cell centre in lattice metres from the south-west corner (x north, y east).
void cell_to_ned(const sarrt::MissionInfo& m, std::int32_t cell, float* x_north, float* y_east) noexcept;

}  // namespace sarrt_hil
