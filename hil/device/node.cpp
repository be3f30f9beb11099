// The node: NodeCore and run_node (see node.hpp). Device code: no heap.
#include "node.hpp"

#include <cstring>

namespace sarrt_hil {

using sarrt::Status;

sarrt::Status NodeCore::start(sarrt::Workspace* ws, const void* pack, std::size_t len,
                              const NodeRunConfig& cfg) noexcept {
  ready_ = false;
  if (ws == nullptr || cfg.plan_iters <= 0 || cfg.update_iters < 0) return Status::kInvalidArgument;
  sarrt::Options opt = sarrt::default_options();
  opt.strategy = cfg.strategy;
  opt.planner = cfg.strategy == sarrt::Strategy::kMcts ? sarrt::default_mcts_options()
                                                       : sarrt::default_mcts_jump_options();
  opt.seed = cfg.seed;
  const Status s = sarrt::init(*ws, pack, len, opt);
  if (s != Status::kOk) return s;
  ws_ = ws;
  cfg_ = cfg;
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
    const Status su = sarrt::update(*ws_, sarrt::Budget{cfg_.update_iters, 0}, nullptr, &rep);
    if (s == Status::kOk) s = su;
  }
  SarDecision d{};
  d.obs_id = obs.obs_id;
  const Status sp = sarrt::plan(*ws_, sarrt::Budget{cfg_.plan_iters, 0}, nullptr, &plan_);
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

namespace {

constexpr std::uint8_t kNodeSys = 1, kNodeComp = 1;  // the vehicle (autopilot component)

struct Sender {
  ByteStream& io;
  NodeStats* st;
  std::uint8_t seq = 0;
  std::uint64_t last_tx_ms = 0;
  bool send(std::uint32_t msgid, const std::uint8_t* payload) noexcept {
    std::uint8_t frame[kMaxFrame];
    const std::int32_t n = encode_frame(msgid, seq++, kNodeSys, kNodeComp, payload, frame);
    if (n <= 0) return false;
    last_tx_ms = io.now_ms();
    if (st != nullptr) ++st->frames_out;
    return io.write(frame, n) == n;
  }
};

void send_ack(Sender& tx, std::uint32_t received, std::uint32_t crc, std::uint8_t state, Status s) noexcept {
  std::uint8_t p[kMaxPayload] = {};
  pack_sar_pack_ack(SarPackAck{received, crc, state, static_cast<std::uint8_t>(s)}, p);
  tx.send(kMsgSarPackAck, p);
}

void send_decision(Sender& tx, const NodeCore& core, const SarDecision& d) noexcept {
  std::uint8_t p[kMaxPayload] = {};
  pack_sar_decision(d, p);
  tx.send(kMsgSarDecision, p);
  const sarrt::PackView* view = core.workspace() != nullptr ? sarrt::pack_view(*core.workspace()) : nullptr;
  if (d.cell >= 0 && view != nullptr) {
    SetPositionTargetLocalNed t{};
    cell_to_ned(*view->mission, d.cell, &t.x, &t.y);
    t.z = -50.0f;              // 50 m above the start
    t.type_mask = 0x0DF8;      // position only (ignore velocity, acceleration, yaw rate)
    t.target_system = 255;     // the harness / GCS
    t.target_component = 0;
    t.coordinate_frame = 1;    // MAV_FRAME_LOCAL_NED
    t.time_boot_ms = d.obs_id;
    std::uint8_t q[kMaxPayload] = {};
    pack_set_position_target_local_ned(t, q);
    tx.send(kMsgSetPositionTargetLocalNed, q);
  }
}

}  // namespace

std::int32_t run_node(ByteStream& io, NodeBuffers& buf, const sarrt::Clock* clock, NodeStats* stats,
                      std::uint32_t heartbeat_ms) noexcept {
  if (stats != nullptr) *stats = NodeStats{};
  Sender tx{io, stats};
  Decoder dec;
  NodeCore core;
  // Pack session: size + CRC of the pack being received / in use.
  bool have_session = false;
  SarPackBegin session{};
  std::uint32_t received = 0;
  std::uint8_t state = 0;  // 0 receiving, 1 ready, 2 failed
  Status init_status = Status::kOk;
  bool have_rx_seq = false;
  std::uint8_t rx_seq = 0;
  std::uint8_t rbuf[512];
  Frame f;

  auto start_core = [&]() {
    const NodeRunConfig cfg{static_cast<sarrt::Strategy>(session.strategy), session.seed,
                            static_cast<std::int64_t>(session.plan_iters),
                            static_cast<std::int64_t>(session.update_iters)};
    const void* pack = buf.rom_pack != nullptr ? buf.rom_pack : static_cast<const void*>(buf.pack_buf);
    init_status = core.start(buf.ws, pack, session.size, cfg);
    state = init_status == Status::kOk ? 1 : 2;
  };

  for (;;) {
    const std::int32_t n = io.read(rbuf, static_cast<std::int32_t>(sizeof(rbuf)), 100);
    if (n < 0) return 0;
    std::int32_t off = 0;
    for (;;) {
      if (off < n) off += dec.push(rbuf + off, n - off);
      if (!dec.poll(&f)) {
        if (off >= n) break;
        continue;
      }
      if (stats != nullptr) {
        ++stats->frames_in;
        if (have_rx_seq && f.seq != static_cast<std::uint8_t>(rx_seq + 1)) ++stats->seq_gaps;
      }
      have_rx_seq = true;
      rx_seq = f.seq;
      switch (f.msgid) {
        case kMsgSarPackBegin: {
          const SarPackBegin b = unpack_sar_pack_begin(f.payload);
          const bool same = have_session && std::memcmp(&b, &session, sizeof(b)) == 0;
          if (same && state != 0) {  // retransmitted BEGIN of the running mission
            send_ack(tx, received, session.crc32, state, init_status);
            break;
          }
          if (!same) {
            session = b;
            have_session = true;
            received = 0;
            state = 0;
            init_status = Status::kOk;
            if (buf.rom_pack != nullptr) {  // in place (flash): that pack or none
              if (buf.preloaded_len == b.size && sarrt::crc32(buf.rom_pack, b.size) == b.crc32) {
                received = b.size;
                start_core();
              } else {
                state = 2;
                init_status = Status::kCapacity;
              }
            } else if (b.size > buf.pack_cap) {
              state = 2;
              init_status = Status::kCapacity;
            } else if (buf.preloaded_len == b.size && sarrt::crc32(buf.pack_buf, b.size) == b.crc32) {
              received = b.size;
              start_core();
            }
          }
          send_ack(tx, received, session.crc32, state, init_status);
          break;
        }
        case kMsgSarPackChunk: {
          if (!have_session) break;
          SarPackChunk c;
          unpack_sar_pack_chunk(f.payload, &c);
          if (stats != nullptr) ++stats->chunks;
          if (state == 0 && c.offset == received && c.len <= kChunkData &&
              static_cast<std::uint64_t>(c.offset) + c.len <= session.size) {
            std::memcpy(reinterpret_cast<std::uint8_t*>(buf.pack_buf) + c.offset, c.data, c.len);
            received += c.len;
            if (received == session.size) {
              if (sarrt::crc32(buf.pack_buf, session.size) == session.crc32) {
                start_core();
              } else {
                received = 0;  // re-request the whole pack
              }
            }
          }
          send_ack(tx, received, session.crc32, state, init_status);
          break;
        }
        case kMsgSarObservation: {
          const SarObservation o = unpack_sar_observation(f.payload);
          SarDecision d{};
          const NodeCore::Apply a = core.apply(o, clock, &d);
          if (a == NodeCore::Apply::kApplied || a == NodeCore::Apply::kDuplicate) {
            if (stats != nullptr) {
              if (a == NodeCore::Apply::kApplied) {
                ++stats->observations_applied;
                stats->decide_us_total += d.decide_us;
              } else {
                ++stats->duplicates;
              }
            }
            send_decision(tx, core, d);
          } else if (a == NodeCore::Apply::kOutOfOrder && stats != nullptr) {
            ++stats->out_of_order;
          }
          break;
        }
        default: break;  // HEARTBEAT, LOCAL_POSITION_NED: telemetry only
      }
    }
    if (stats != nullptr) stats->crc_errors = dec.crc_errors;
    if (io.now_ms() - tx.last_tx_ms >= heartbeat_ms) {
      std::uint8_t p[kMaxPayload] = {};
      // MAV_TYPE_QUADROTOR 2, MAV_AUTOPILOT_GENERIC 0, custom mode flag, MAV_STATE_ACTIVE 4, version 3.
      pack_heartbeat(Heartbeat{core.next_id(), 2, 0, 1, static_cast<std::uint8_t>(core.ready() ? 4 : 3), 3}, p);
      tx.send(kMsgHeartbeat, p);
    }
  }
}

}  // namespace sarrt_hil
