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
#include <cstddef>
#include <cstdint>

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

/// How the node runs the search (from SAR_PACK_BEGIN).
struct NodeRunConfig {
  sarrt::Strategy strategy;
  std::uint64_t seed;
  std::int64_t plan_iters;    ///< MCTS iterations per decision (> 0)
  std::int64_t update_iters;  ///< factorizations per part per update; 0: no posterior update (lawnmower)
};

/// Observation -> decision, exactly once per id. Shared by the in-process
/// mode and run_node, so both give identical decisions for the same inputs.
class NodeCore {
 public:
  enum class Apply : std::uint8_t { kApplied, kDuplicate, kOutOfOrder, kNotReady };

  /// Initializes the runtime on the pack (kept by reference: must outlive
  /// the core). Returns init's status; on failure the core is not ready.
  sarrt::Status start(sarrt::Workspace* ws, const void* pack, std::size_t len, const NodeRunConfig& cfg) noexcept;
  /// Applies obs if obs.obs_id is the next id (observe or move_to, update,
  /// plan) and writes the decision; answers the last applied id with the
  /// stored decision (kDuplicate); drops anything else. clock (may be null)
  /// only times the step (decide_us). Time: one update + one plan.
  Apply apply(const SarObservation& obs, const sarrt::Clock* clock, SarDecision* out) noexcept;

  bool ready() const noexcept { return ready_; }
  std::uint32_t next_id() const noexcept { return next_id_; }
  const sarrt::Plan& last_plan() const noexcept { return plan_; }
  sarrt::Workspace* workspace() const noexcept { return ws_; }

 private:
  sarrt::Workspace* ws_ = nullptr;
  NodeRunConfig cfg_{};
  bool ready_ = false;
  std::uint32_t next_id_ = 0;
  SarDecision last_{};
  sarrt::Plan plan_{};
};

/// Memory of the node loop (caller-owned).
struct NodeBuffers {
  sarrt::Workspace* ws;
  std::uint64_t* pack_buf;     ///< 8-byte aligned pack storage
  std::size_t pack_cap;        ///< bytes
  std::size_t preloaded_len;   ///< > 0: a pack already in pack_buf (file, flash); a BEGIN with its size+CRC skips the transfer
  /// Non-null: a read-only pack of preloaded_len bytes used in place (flash on
  /// a microcontroller; 8-byte aligned) instead of pack_buf. The node never
  /// downloads then: a BEGIN of any other pack is refused (kCapacity).
  const void* rom_pack = nullptr;
};

/// Counters of the node loop.
struct NodeStats {
  std::uint32_t frames_in, frames_out, crc_errors, seq_gaps;
  std::uint32_t observations_applied, duplicates, out_of_order, chunks;
  std::uint64_t decide_us_total;
};

/// The node's main loop: receives the pack (or takes the preloaded one),
/// then answers observations until the stream closes. Sends HEARTBEAT every
/// heartbeat_ms of silence. Returns 0 when the stream closed. clock may be
/// null (decide_us = 0).
std::int32_t run_node(ByteStream& io, NodeBuffers& buf, const sarrt::Clock* clock, NodeStats* stats,
                      std::uint32_t heartbeat_ms = 1000) noexcept;

/// Cell centre in local NED metres (x north, y east) of a mission's lattice.
void cell_to_ned(const sarrt::MissionInfo& m, std::int32_t cell, float* x_north, float* y_east) noexcept;

}  // namespace sarrt_hil
