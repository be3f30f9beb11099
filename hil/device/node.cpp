// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The node: NodeCore and run_node (see node.hpp). Device code: no heap.
#include "node.hpp"

#include <cstring>

namespace sarrt_hil {

using sarrt::Status;

/// Bytes of the live pack scrubbed per loop step (issue 14): verify_pack
/// re-checks the pack's CRC incrementally between decisions, about 10
/// instructions per byte (sarrt/scrub.hpp), so a step costs ~40 k
/// instructions and an 800 KB pack is covered in ~200 steps.
constexpr std::size_t kScrubBytesPerStep = 4096;

// ---- NodeLink ------------------------------------------------------------------
bool NodeLink::send(std::uint32_t msgid, const std::uint8_t* payload) noexcept {
  std::uint8_t frame[kMaxFrame];
  if (lock_ != nullptr) lock_->lock();
  const std::int32_t n = encode_frame(msgid, seq_++, cfg_.sysid, cfg_.compid, payload, frame);
  bool ok = n > 0 && io_.write(frame, n) == n;
  last_tx_ms_.store(static_cast<std::uint32_t>(io_.now_ms()), std::memory_order_relaxed);
  frames_out_.fetch_add(1, std::memory_order_relaxed);
  if (lock_ != nullptr) lock_->unlock();
  return ok;
}

bool NodeLink::heartbeat() noexcept {
  std::uint8_t p[kMaxPayload] = {};
  // base_mode 0x01 (custom mode enabled), MAVLink version 3.
  const std::uint8_t r = ready.load(std::memory_order_relaxed);
  const std::uint8_t state = r == 1 ? kStateActive : r == 2 ? kStateBoot : kStateStandby;
  pack_heartbeat(Heartbeat{held.load(std::memory_order_relaxed), kTypeOnboardController, kAutopilotInvalid, 1, state, 3},
                 p);
  return send(kMsgHeartbeat, p);
}

// ---- NodeCore ------------------------------------------------------------------
sarrt::Status NodeCore::start(sarrt::Workspace* ws, const void* pack, std::size_t len, const NodeRunConfig& cfg,
                              const NodeConfig& limits) noexcept {
  if (ws == nullptr) return Status::kInvalidArgument;
  return start_on(ws, nullptr, pack, len, cfg, limits);
}

sarrt::Status NodeCore::start(const sarrt::Memory& mem, const void* pack, std::size_t len, const NodeRunConfig& cfg,
                              const NodeConfig& limits) noexcept {
  return start_on(nullptr, &mem, pack, len, cfg, limits);
}

sarrt::Status NodeCore::start_on(sarrt::Workspace* ws, const sarrt::Memory* mem, const void* pack, std::size_t len,
                                 const NodeRunConfig& cfg, const NodeConfig& limits) noexcept {
  if (cfg.plan_iters <= 0 || cfg.plan_iters > limits.max_plan_iters || cfg.update_iters < 0 ||
      cfg.update_iters > limits.max_update_iters || static_cast<std::uint32_t>(cfg.strategy) > 3u)
    return Status::kInvalidArgument;
  sarrt::Options opt = sarrt::default_options();
  opt.strategy = cfg.strategy;
  opt.planner = cfg.strategy == sarrt::Strategy::kMcts ? sarrt::default_mcts_options()
                                                       : sarrt::default_mcts_jump_options();
  if (cfg.planner != nullptr) opt.planner = *cfg.planner;
  opt.seed = cfg.seed;
  opt.posterior_draw_hold = cfg.posterior_draw_hold;
  opt.posterior_draw_shrink = cfg.posterior_draw_shrink;
  opt.knowledge_gradient = cfg.knowledge_gradient;
  // init validates the pack; on failure ws keeps its previous state, and so
  // does this core (the previous mission goes on).
  const Status s = mem != nullptr ? sarrt::init(*mem, pack, len, opt, &ws) : sarrt::init(*ws, pack, len, opt);
  if (s != Status::kOk) return s;
  ws_ = ws;
  pack_ = pack;
  cfg_ = cfg;
  deadline_ns_ = static_cast<std::uint64_t>(limits.decision_deadline_ms) * 1000000ull;
  next_id_ = 0;
  last_ = SarDecision{};
  ready_ = true;
  return Status::kOk;
}

NodeCore::Apply NodeCore::apply(const SarObservation& obs, const sarrt::Clock* clock, SarDecision* out) noexcept {
  if (!ready_) return Apply::kNotReady;
  if (next_id_ > 0 && obs.obs_id == next_id_ - 1) {
    *out = last_;
    return Apply::kDuplicate;
  }
  if (obs.obs_id != next_id_) return Apply::kOutOfOrder;
  // A start message must come first and only first; anything else at id 0
  // is still accepted as the start (the harness defines the first action).
  const std::uint64_t t0 = clock != nullptr ? clock->now_ns(clock->ctx) : 0;
  // The decision's deadline (update + plan) from the node's configuration;
  // none without a clock (then the iteration caps alone bound the time).
  const std::uint64_t deadline = clock != nullptr && deadline_ns_ > 0 ? t0 + deadline_ns_ : 0;
  const sarrt::Clock* dclock = deadline != 0 ? clock : nullptr;
  Status s = Status::kOk;
  bool new_data = false;
  if (obs.obs_id > 0) {
    if (obs.kind == 0) {
      const sarrt::Observation o{obs.cell, static_cast<double>(obs.detected), static_cast<double>(obs.injured),
                                 static_cast<double>(obs.explored_fraction)};
      s = sarrt::observe(*ws_, o);
      new_data = s == Status::kOk;
    } else if (obs.kind == 1) {
      s = sarrt::move_to(*ws_, obs.cell);
    }
  }
  if (new_data && cfg_.update_iters > 0) {
    sarrt::UpdateReport rep{};
    const Status su = sarrt::update(*ws_, sarrt::Budget{cfg_.update_iters, deadline}, dclock, &rep);
    if (s == Status::kOk) s = su;
  }
  SarDecision d{};
  d.obs_id = obs.obs_id;
  const Status sp = sarrt::plan(*ws_, sarrt::Budget{cfg_.plan_iters, deadline}, dclock, &plan_);
  if (sp == Status::kOk) {
    d.cell = plan_.action.cell;
    d.kind = static_cast<std::uint8_t>(plan_.action.kind);
    d.expected_cost = static_cast<float>(plan_.expected_cost);
    d.iterations = static_cast<std::uint32_t>(plan_.diag.iterations);
  } else {
    d.cell = -1;
    s = sp;
  }
  d.remaining_expected = static_cast<float>(sarrt::remaining_expected(*ws_));
  d.status = static_cast<std::uint8_t>(s);
  if (clock != nullptr) d.decide_us = static_cast<std::uint32_t>((clock->now_ns(clock->ctx) - t0) / 1000u);
  last_ = d;
  ++next_id_;
  *out = d;
  return Apply::kApplied;
}

void cell_to_ned(const sarrt::MissionInfo& m, std::int32_t cell, float* x_north, float* y_east) noexcept {
  const std::int32_t nx = static_cast<std::int32_t>(m.nx);
  const std::int32_t i = cell % nx, j = cell / nx;
  *x_north = static_cast<float>((j + 0.5) * m.hy);
  *y_east = static_cast<float>((i + 0.5) * m.hx);
}

// ---- the loop --------------------------------------------------------------------
namespace {

void send_ack(NodeLink& tx, const SarPackAck& a0, std::uint8_t ts, std::uint8_t tc) noexcept {
  SarPackAck a = a0;
  a.target_system = ts;
  a.target_component = tc;
  std::uint8_t p[kMaxPayload] = {};
  pack_sar_pack_ack(a, p);
  tx.send(kMsgSarPackAck, p);
}

void send_setpoint(NodeLink& tx, const sarrt::MissionInfo& m, const LocalFrame& frame, std::int32_t cell,
                   std::uint32_t t_ms) noexcept {
  SetPositionTargetLocalNed t{};
  float gn = 0, ge = 0;
  cell_to_ned(m, cell, &gn, &ge);
  lattice_to_local(frame, gn, ge, &t.x, &t.y);
  t.z = -tx.config().altitude_m;
  t.type_mask = 0x0DF8;  // position only (ignore velocity, acceleration, yaw rate)
  t.target_system = tx.config().sysid;  // our vehicle's autopilot
  t.target_component = tx.config().autopilot_compid;
  t.coordinate_frame = 1;  // MAV_FRAME_LOCAL_NED
  t.time_boot_ms = t_ms;
  std::uint8_t q[kMaxPayload] = {};
  pack_set_position_target_local_ned(t, q);
  tx.send(kMsgSetPositionTargetLocalNed, q);
}

bool bit(const std::uint32_t* b, std::uint32_t i) noexcept { return ((b[i >> 5] >> (i & 31u)) & 1u) != 0; }
void set_bit(std::uint32_t* b, std::uint32_t i) noexcept { b[i >> 5] |= 1u << (i & 31u); }

/// The pack sessions of a node: the live pack (a mission may run on it) and
/// one transfer into the other buffer.
struct Packs {
  NodeBuffers& buf;
  const void* live = nullptr;  // pack the core runs on (validated by init)
  std::uint32_t live_crc = 0, live_size = 0;
  bool have_live_session = false;
  SarPackBegin live_session{};
  // Transfer in progress (into `rx`, never the live buffer).
  bool rx_active = false;
  SarPackBegin rx_session{};
  std::uint64_t* rx = nullptr;
  std::uint32_t rx_chunks = 0, next_missing = 0;
  // Last refusal (state 2) and its status.
  bool have_refused = false;
  SarPackBegin refused{};
  Status refused_status = Status::kOk;

  std::uint64_t* free_buffer() const noexcept {
    const void* a = buf.pack_buf;
    if (live == nullptr || live != a) return buf.pack_buf;
    return buf.pack_buf2;  // may be null: no second buffer
  }
  std::uint32_t bitmap_after(std::uint32_t from) const noexcept {
    if (buf.chunk_bits == nullptr) return 0;
    std::uint32_t m = 0;
    for (std::uint32_t k = 0; k < 32; ++k) {
      const std::uint32_t c = from + 1 + k;
      if (c < rx_chunks && bit(buf.chunk_bits, c)) m |= 1u << k;
    }
    return m;
  }
};

}  // namespace

std::int32_t run_node(ByteStream& io, NodeBuffers& buf, const sarrt::Clock* clock, NodeStats* stats,
                      std::uint32_t heartbeat_ms) noexcept {
  NodeConfig cfg;
  cfg.heartbeat_ms = heartbeat_ms;
  NodeLink link(io, cfg);
  return run_node(link, buf, clock, stats);
}

std::int32_t run_node(NodeLink& tx, NodeBuffers& buf, const sarrt::Clock* clock, NodeStats* stats) noexcept {
  NodeStats local{};
  NodeStats& st = stats != nullptr ? *stats : local;
  st = NodeStats{};
  const NodeConfig& cfg = tx.config();
  ByteStream& io = tx.io();
  Decoder dec;
  NodeCore core;
  Packs pk{buf};
  bool have_rx_seq = false;
  std::uint8_t rx_seq = 0;
  std::uint8_t rbuf[512];
  Frame f;
  // Peer (harness / GCS) the answers go to: the sender of the last accepted frame.
  std::uint8_t peer_sys = 0, peer_comp = 0;
  // Commands only from the configured peer (0: any; docs/link-protocol.md, Identity).
  auto from_peer = [&cfg](const Frame& fr) {
    return (cfg.peer_sysid == 0 || fr.sysid == cfg.peer_sysid) && (cfg.peer_compid == 0 || fr.compid == cfg.peer_compid);
  };
  // A SAR_* command is taken only if it is addressed to this node and comes
  // from its peer; anything else is counted (misaddressed, foreign) and dropped.
  auto accepted = [&](std::uint8_t target_sys, std::uint8_t target_comp, const Frame& fr) {
    if (!addressed_to(target_sys, target_comp, cfg.sysid, cfg.compid)) {
      ++st.misaddressed;
      return false;
    }
    if (!from_peer(fr)) {
      ++st.foreign;
      return false;
    }
    return true;
  };
  // Setpoint stream of the current move (until its observation arrives).
  bool moving = false;
  std::int32_t move_cell = -1;
  std::uint64_t last_setpoint_ms = 0;
  std::uint64_t last_heartbeat_ms = 0;
  // The vehicle's local origin (GPS_GLOBAL_ORIGIN from our autopilot) and the
  // lattice-to-local frame of the running mission.
  bool have_origin = false;
  GpsGlobalOrigin origin{};
  LocalFrame frame{};
  // The running mission's lattice, copied when init validated it: setpoints
  // never read the live pack, which may have changed since (a transfer into
  // the only buffer, a bit flip; found by fuzz_node: nx 0, division by zero,
  // tests/fuzz/repro_node/setpoint_after_live_pack_changed.bin).
  sarrt::MissionInfo mission{};
  auto update_frame = [&]() {
    frame = LocalFrame{};
    if (have_origin && core.ready()) frame = local_frame(mission, origin.latitude * 1e-7, origin.longitude * 1e-7);
  };
  bool first_heartbeat = true;

  auto publish = [&]() {
    tx.held.store(core.ready() ? core.next_id() : 0u, std::memory_order_relaxed);
    tx.ready.store(core.ready() ? 1 : 0, std::memory_order_relaxed);
  };
  // True once verify_pack (or update/plan's guard) found the live pack changed.
  auto live_corrupt = [&]() {
    return core.ready() && sarrt::verify_pack(*core.workspace(), 0, nullptr) == Status::kCorruptPack;
  };
  bool corrupt_reported = false;
  auto ack_for = [&](const SarPackBegin& b, std::uint32_t acked) {
    SarPackAck a{};
    a.crc32 = b.crc32;
    a.acked = acked;
    if (pk.live != nullptr && core.ready() && pk.have_live_session && same_session(b, pk.live_session) &&
        live_corrupt()) {
      a.state = 2;  // the scrub found the live pack changed: refused until a good pack is started
      a.init_status = static_cast<std::uint8_t>(Status::kCorruptPack);
    } else if (pk.live != nullptr && core.ready() && pk.have_live_session && same_session(b, pk.live_session)) {
      a.state = 1;
      a.next_missing = (pk.live_size + kChunkData - 1) / kChunkData;
      a.observations = core.next_id();
    } else if (pk.rx_active && same_session(b, pk.rx_session)) {
      a.state = 0;
      a.next_missing = pk.next_missing;
      a.bitmap = pk.bitmap_after(pk.next_missing);
    } else if (pk.have_refused && same_session(b, pk.refused)) {
      a.state = 2;
      a.init_status = static_cast<std::uint8_t>(pk.refused_status);
    } else {
      a.state = 2;  // no such session (e.g. chunks of a transfer that was replaced)
      a.init_status = static_cast<std::uint8_t>(Status::kInvalidArgument);
    }
    send_ack(tx, a, peer_sys, peer_comp);
  };
  auto refuse = [&](const SarPackBegin& b, Status s) {
    pk.have_refused = true;
    pk.refused = b;
    pk.refused_status = s;
    ++st.packs_refused;
  };
  // Starts the mission of session b on a validated-by-CRC pack p (init
  // validates it fully); on failure the previous mission (if any) goes on.
  auto start_on = [&](const SarPackBegin& b, const void* p, bool from_journal = false) {
    const NodeRunConfig rc{static_cast<sarrt::Strategy>(b.strategy), b.seed, static_cast<std::int64_t>(b.plan_iters),
                           static_cast<std::int64_t>(b.update_iters)};
    const Status s = buf.mem != nullptr ? core.start(*buf.mem, p, b.size, rc, cfg) : core.start(buf.ws, p, b.size, rc, cfg);
    if (s != Status::kOk) {
      refuse(b, s);
      return;
    }
    if (p != pk.live && pk.live != nullptr) ++st.packs_switched;
    if (buf.journal != nullptr && !from_journal && !buf.journal->begin_session(b)) ++st.journal_errors;
    if (p == pk.rx && buf.on_pack_ready != nullptr) buf.on_pack_ready(buf.ctx, p, b.size);
    // A transfer into the buffer this mission now runs on (a preloaded pack
    // started while another pack was arriving in that buffer) ends here: its
    // chunks must never reach a live pack. The sender's next chunk is
    // answered "no such session" and it begins again, into the free buffer.
    // (Found by fuzz_node: tests/fuzz/repro_node/preloaded_start_during_transfer.bin.)
    if (pk.rx_active && static_cast<const void*>(pk.rx) == p) pk.rx_active = false;
    pk.live = p;
    pk.live_crc = b.crc32;
    pk.live_size = b.size;
    pk.live_session = b;
    pk.have_live_session = true;
    corrupt_reported = false;
    moving = false;
    mission = *sarrt::pack_view(*core.workspace())->mission;
    update_frame();
  };

  // Restart: recover the journal and replay it on the pack it belongs to.
  if (buf.journal != nullptr) {
    tx.ready.store(2, std::memory_order_relaxed);  // MAV_STATE_BOOT while it recovers and replays
    Journal& j = *buf.journal;
    const std::uint32_t held = j.recover();
    st.journal_dropped_bytes = j.dropped_bytes();
    if (j.have_session()) {
      const SarPackBegin& b = j.session();
      const void* p = nullptr;
      if (buf.rom_pack != nullptr && buf.preloaded_len == b.size && sarrt::crc32(buf.rom_pack, b.size) == b.crc32)
        p = buf.rom_pack;
      else if (buf.rom_pack == nullptr && buf.pack_buf != nullptr && buf.preloaded_len == b.size &&
               sarrt::crc32(buf.pack_buf, b.size) == b.crc32)
        p = buf.pack_buf;
      if (p != nullptr) start_on(b, p, true);
      if (core.ready()) {
        for (std::uint32_t i = 0; i < held; ++i) {
          SarObservation o{};
          SarDecision d{};
          if (!j.observation(i, &o) || core.apply(o, clock, &d) != NodeCore::Apply::kApplied) {
            j.truncate_observations(i);  // cannot be applied: dropped, the harness resends it
            break;
          }
          ++st.replayed;
        }
      }
    }
    publish();
  }

  for (;;) {
    const std::int32_t n = io.read(rbuf, static_cast<std::int32_t>(sizeof(rbuf)), 50);
    if (n < 0) return 0;
    std::size_t off = 0;
    const std::size_t un = n > 0 ? static_cast<std::size_t>(n) : 0u;
    for (;;) {
      if (off < un) off += dec.push(rbuf + off, un - off);
      if (!dec.poll(&f)) {
        if (off >= un) break;
        continue;
      }
      ++st.frames_in;
      if (have_rx_seq && f.seq != static_cast<std::uint8_t>(rx_seq + 1)) ++st.seq_gaps;
      have_rx_seq = true;
      rx_seq = f.seq;
      switch (f.msgid) {
        case kMsgSarPackBegin: {
          const SarPackBegin b = unpack_sar_pack_begin(f.payload);
          if (!accepted(b.target_system, b.target_component, f)) break;
          peer_sys = f.sysid, peer_comp = f.compid;
          if (pk.have_live_session && same_session(b, pk.live_session) && core.ready() && !live_corrupt()) {
            ack_for(b, kAckOfBegin);  // a retransmitted BEGIN of the running mission
            break;
          }
          if (pk.rx_active && same_session(b, pk.rx_session)) {  // resume the transfer
            ack_for(b, kAckOfBegin);
            break;
          }
          if (b.plan_iters == 0 || b.plan_iters > cfg.max_plan_iters || b.update_iters > cfg.max_update_iters ||
              b.strategy > 3u || b.size == 0) {
            refuse(b, Status::kInvalidArgument);  // beyond the node's limits: nothing changes
            ack_for(b, kAckOfBegin);
            break;
          }
          if (pk.live != nullptr && b.crc32 == pk.live_crc && b.size == pk.live_size && !live_corrupt()) {
            start_on(b, pk.live);  // a new mission on the pack in use (validated again by init)
          } else if (buf.rom_pack != nullptr) {  // in place (flash): that pack or none
            if (buf.preloaded_len == b.size && sarrt::crc32(buf.rom_pack, b.size) == b.crc32)
              start_on(b, buf.rom_pack);
            else
              refuse(b, Status::kCapacity);
          } else if (b.size > buf.pack_cap) {
            refuse(b, Status::kCapacity);
          } else if (pk.live == nullptr && buf.preloaded_len == b.size &&
                     sarrt::crc32(buf.pack_buf, b.size) == b.crc32) {
            start_on(b, buf.pack_buf);
          } else {
            std::uint64_t* rx = pk.free_buffer();
            if (rx == nullptr) {
              refuse(b, Status::kCapacity);  // one buffer, a mission on it: never overwritten
            } else {
              pk.rx_active = true;
              pk.rx_session = b;
              pk.rx = rx;
              pk.rx_chunks = (b.size + kChunkData - 1) / kChunkData;
              pk.next_missing = 0;
              if (buf.chunk_bits != nullptr)
                std::memset(buf.chunk_bits, 0, ((pk.rx_chunks >> 5) + 1) * sizeof(std::uint32_t));
            }
          }
          ack_for(b, kAckOfBegin);
          break;
        }
        case kMsgSarPackChunk: {
          SarPackChunk c;
          unpack_sar_pack_chunk(f.payload, &c);
          if (!accepted(c.target_system, c.target_component, f)) break;
          ++st.chunks;
          if (!pk.rx_active || c.crc32 != pk.rx_session.crc32) {
            ++st.chunks_stale;
            // A late chunk of the live pack's transfer: tell the sender it is done.
            if (pk.have_live_session && c.crc32 == pk.live_crc) ack_for(pk.live_session, c.chunk);
            break;
          }
          const SarPackBegin sess = pk.rx_session;
          const std::uint64_t off0 = static_cast<std::uint64_t>(c.chunk) * kChunkData;
          const std::uint32_t want = c.chunk < pk.rx_chunks
                                         ? (c.chunk + 1 == pk.rx_chunks ? sess.size - c.chunk * kChunkData
                                                                        : static_cast<std::uint32_t>(kChunkData))
                                         : 0u;
          if (c.chunk >= pk.rx_chunks || c.len != want) {
            ++st.chunks_stale;
            break;
          }
          const bool held = buf.chunk_bits != nullptr ? bit(buf.chunk_bits, c.chunk) : c.chunk < pk.next_missing;
          const bool take = !held && (buf.chunk_bits != nullptr || c.chunk == pk.next_missing);
          if (held) ++st.chunks_duplicate;
          if (take) {
            std::memcpy(reinterpret_cast<std::uint8_t*>(pk.rx) + off0, c.data, c.len);
            if (buf.chunk_bits != nullptr) {
              set_bit(buf.chunk_bits, c.chunk);
              while (pk.next_missing < pk.rx_chunks && bit(buf.chunk_bits, pk.next_missing)) ++pk.next_missing;
            } else {
              ++pk.next_missing;
            }
            if (pk.next_missing == pk.rx_chunks) {
              pk.rx_active = false;
              if (sarrt::crc32(pk.rx, sess.size) == sess.crc32) {
                start_on(sess, pk.rx);  // the switch: only now, and only if init validates it
              } else {
                pk.rx_active = true;  // corrupted in memory: re-request everything
                pk.next_missing = 0;
                if (buf.chunk_bits != nullptr)
                  std::memset(buf.chunk_bits, 0, ((pk.rx_chunks >> 5) + 1) * sizeof(std::uint32_t));
              }
            }
          }
          // Names the chunk only if the node holds it (a chunk it could not
          // keep, out of order without a bitmap, is answered like a BEGIN).
          ack_for(sess, held || take ? c.chunk : kAckOfBegin);
          break;
        }
        case kMsgSarObservation: {
          const SarObservation o = unpack_sar_observation(f.payload);
          if (!accepted(o.target_system, o.target_component, f)) break;
          peer_sys = f.sysid, peer_comp = f.compid;
          SarDecision d{};
          const NodeCore::Apply a = core.apply(o, clock, &d);
          if (a == NodeCore::Apply::kApplied || a == NodeCore::Apply::kDuplicate) {
            if (a == NodeCore::Apply::kApplied) {
              // Durable before the answer: a crash after this point replays it.
              if (buf.journal != nullptr && !buf.journal->append(o)) ++st.journal_errors;
              ++st.observations_applied;
              st.decide_us_total += d.decide_us;
            } else {
              ++st.duplicates;
            }
            d.target_system = peer_sys;
            d.target_component = peer_comp;
            std::uint8_t p[kMaxPayload] = {};
            pack_sar_decision(d, p);
            tx.send(kMsgSarDecision, p);
            moving = d.cell >= 0;
            move_cell = d.cell;
            if (moving) {
              send_setpoint(tx, mission, frame, move_cell, d.obs_id);
              last_setpoint_ms = io.now_ms();
            }
          } else if (a == NodeCore::Apply::kOutOfOrder) {
            ++st.out_of_order;
          }
          break;
        }
        case kMsgGpsGlobalOrigin: {
          if (f.sysid != cfg.sysid || f.compid != cfg.autopilot_compid) {  // only our vehicle's origin
            ++st.foreign;
            break;
          }
          const GpsGlobalOrigin g = unpack_gps_global_origin(f.payload);
          if (!have_origin || g.latitude != origin.latitude || g.longitude != origin.longitude) {
            origin = g;
            have_origin = true;
            update_frame();
          }
          break;
        }
        default: break;  // HEARTBEAT, LOCAL_POSITION_NED: telemetry
      }
      publish();
    }
    st.crc_errors = dec.crc_errors;
    st.v1_dropped = dec.v1_frames;
    st.signed_dropped = dec.signed_frames;
    st.unknown_dropped = dec.unknown_msgs;
    // Scrub the live pack between decisions: once a pass finds it changed,
    // update/plan refuse (decisions carry kCorruptPack, the last good belief
    // and plan stay), and the node says so once with an ACK of the live
    // session in state 2 (kCorruptPack); a BEGIN of the same pack then
    // transfers it again into the free buffer.
    if (core.ready() && sarrt::verify_pack(*core.workspace(), kScrubBytesPerStep, nullptr) == Status::kCorruptPack &&
        !corrupt_reported && pk.have_live_session) {
      corrupt_reported = true;
      ack_for(pk.live_session, kAckOfBegin);
    }
    const std::uint64_t now = io.now_ms();
    if (moving && core.ready() && now - last_setpoint_ms >= cfg.setpoint_ms) {
      send_setpoint(tx, mission, frame, move_cell, static_cast<std::uint32_t>(now));
      last_setpoint_ms = now;
    }
    if (cfg.heartbeat_ms > 0 && (first_heartbeat || now - last_heartbeat_ms >= cfg.heartbeat_ms)) {
      publish();
      if (!tx.heartbeat()) return 0;  // the peer is gone (EOF / broken pipe)
      last_heartbeat_ms = now;
      first_heartbeat = false;
    }
    st.frames_out = tx.frames_out();
  }
}

}  // namespace sarrt_hil
