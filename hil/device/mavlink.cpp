// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// MAVLink v2 framing (see mavlink.hpp). Device code: no heap, no exceptions.
#include "mavlink.hpp"

#include <cstring>

namespace sarrt_hil {

namespace {

// CRC_EXTRA from the field definitions (MAVLink spec, "CRC_EXTRA
// calculation"); verified by hil/tests/test_hil_mavlink.cpp. Lengths are the
// full payload lengths (MISSION_ITEM_INT includes its mission_type extension).
constexpr MsgInfo kTable[] = {
    {kMsgHeartbeat, 50, 9},
    {kMsgLocalPositionNed, 185, 28},
    {kMsgGpsGlobalOrigin, 39, 20},
    {kMsgMissionItemInt, 38, 38},
    {kMsgSetPositionTargetLocalNed, 143, 53},
    {kMsgSarObservation, 105, kSarObservationLen},
    {kMsgSarDecision, 224, kSarDecisionLen},
    {kMsgSarPackBegin, 133, kSarPackBeginLen},
    {kMsgSarPackChunk, 59, kSarPackChunkLen},
    {kMsgSarPackAck, 212, kSarPackAckLen},
};
constexpr std::int32_t kTableSize = static_cast<std::int32_t>(sizeof(kTable) / sizeof(kTable[0]));

}  // namespace

const MsgInfo* msg_info(std::uint32_t id) noexcept {
  for (const MsgInfo& m : kTable)
    if (m.id == id) return &m;
  return nullptr;
}
std::int32_t msg_table_size() noexcept { return kTableSize; }
const MsgInfo& msg_table_entry(std::int32_t i) noexcept { return kTable[i]; }

std::uint16_t crc_accumulate(std::uint8_t b, std::uint16_t crc) noexcept {
  std::uint8_t tmp = static_cast<std::uint8_t>(b ^ static_cast<std::uint8_t>(crc & 0xFFu));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
}

std::uint16_t crc_accumulate(const std::uint8_t* p, std::size_t n, std::uint16_t crc) noexcept {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(p[i], crc);
  return crc;
}

std::int32_t encode_frame(std::uint32_t msgid, std::uint8_t seq, std::uint8_t sysid, std::uint8_t compid,
                          const std::uint8_t* payload, std::uint8_t* out) noexcept {
  const MsgInfo* info = msg_info(msgid);
  if (info == nullptr) return 0;
  std::int32_t len = info->len;
  while (len > 1 && payload[len - 1] == 0) --len;  // v2 truncation of trailing zeros
  out[0] = kStx;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;  // incompat flags
  out[3] = 0;  // compat flags
  out[4] = seq;
  out[5] = sysid;
  out[6] = compid;
  out[7] = static_cast<std::uint8_t>(msgid & 0xFFu);
  out[8] = static_cast<std::uint8_t>((msgid >> 8) & 0xFFu);
  out[9] = static_cast<std::uint8_t>((msgid >> 16) & 0xFFu);
  std::memcpy(out + kHeaderLen, payload, static_cast<std::size_t>(len));
  std::uint16_t crc = crc_accumulate(out + 1, static_cast<std::size_t>(kHeaderLen - 1 + len), 0xFFFF);
  crc = crc_accumulate(info->crc_extra, crc);
  out[kHeaderLen + len] = static_cast<std::uint8_t>(crc & 0xFFu);
  out[kHeaderLen + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return kHeaderLen + len + 2;
}

std::size_t Decoder::push(const std::uint8_t* p, std::size_t n) noexcept {
  const std::size_t room = sizeof(buf_) - static_cast<std::size_t>(n_);
  const std::size_t k = n < room ? n : room;
  if (k > 0) std::memcpy(buf_ + n_, p, k);
  n_ += static_cast<std::int32_t>(k);
  return k;
}

void Decoder::drop(std::int32_t k) noexcept {
  std::memmove(buf_, buf_ + k, static_cast<std::size_t>(n_ - k));
  n_ -= k;
}

bool Decoder::poll(Frame* f) noexcept {
  for (;;) {
    // Skip to the next STX.
    std::int32_t s = 0;
    while (s < n_ && buf_[s] != kStx && buf_[s] != kStxV1) ++s;
    if (s > 0) {
      bytes_skipped += static_cast<std::uint32_t>(s);
      drop(s);
    }
    if (n_ >= 1 && buf_[0] == kStxV1) {
      // MAVLink v1: STX len seq sys comp msgid payload crc. Skipped whole
      // (and counted) when its CRC verifies for a message we know; anything
      // else loses its STX byte only.
      if (n_ < 6) return false;
      const std::int32_t len1 = buf_[1];
      const MsgInfo* i1 = msg_info(buf_[5]);
      if (i1 == nullptr) {
        ++bytes_skipped;
        drop(1);
        continue;
      }
      if (n_ < 6 + len1 + 2) return false;
      std::uint16_t c1 = crc_accumulate(buf_ + 1, static_cast<std::size_t>(5 + len1), 0xFFFF);
      c1 = crc_accumulate(i1->crc_extra, c1);
      if (buf_[6 + len1] == (c1 & 0xFFu) && buf_[7 + len1] == (c1 >> 8)) {
        ++v1_frames;
        bytes_skipped += static_cast<std::uint32_t>(8 + len1);
        drop(8 + len1);
      } else {
        ++bytes_skipped;
        drop(1);
      }
      continue;
    }
    if (n_ < kHeaderLen) return false;
    const std::int32_t len = buf_[1];
    const std::uint8_t incompat = buf_[2];
    const std::uint32_t msgid = static_cast<std::uint32_t>(buf_[7]) | (static_cast<std::uint32_t>(buf_[8]) << 8) |
                                (static_cast<std::uint32_t>(buf_[9]) << 16);
    const MsgInfo* info = msg_info(msgid);
    // Unknown message, unknown incompat flags or a payload longer than the
    // message: cannot be one of ours; resync after this STX.
    if (info == nullptr || (incompat & ~0x01u) != 0 || len > info->len || len == 0) {
      if (info == nullptr) ++unknown_msgs;
      ++bytes_skipped;
      drop(1);
      continue;
    }
    const std::int32_t total = kHeaderLen + len + 2 + ((incompat & 0x01u) != 0 ? kSignatureLen : 0);
    if (n_ < total) return false;
    std::uint16_t crc = crc_accumulate(buf_ + 1, static_cast<std::size_t>(kHeaderLen - 1 + len), 0xFFFF);
    crc = crc_accumulate(info->crc_extra, crc);
    const std::uint16_t got = static_cast<std::uint16_t>(buf_[kHeaderLen + len] |
                                                         (static_cast<std::uint16_t>(buf_[kHeaderLen + len + 1]) << 8));
    if (crc != got) {  // bad CRC: drop the STX only
      ++crc_errors;
      ++bytes_skipped;
      drop(1);
      continue;
    }
    if ((incompat & 0x01u) != 0) {  // signed: we hold no key, so never trust it; skip it whole
      ++signed_frames;
      bytes_skipped += static_cast<std::uint32_t>(total);
      drop(total);
      continue;
    }
    f->compat = buf_[3];
    f->seq = buf_[4];
    f->sysid = buf_[5];
    f->compid = buf_[6];
    f->msgid = msgid;
    f->len = static_cast<std::uint8_t>(len);
    std::memcpy(f->payload, buf_ + kHeaderLen, static_cast<std::size_t>(len));
    std::memset(f->payload + len, 0, static_cast<std::size_t>(kMaxPayload - len));
    drop(total);
    ++frames_ok;
    return true;
  }
}

// ---- little-endian access --------------------------------------------------
void put_u8(std::uint8_t* p, std::int32_t off, std::uint8_t v) noexcept { p[off] = v; }
void put_u16(std::uint8_t* p, std::int32_t off, std::uint16_t v) noexcept {
  p[off] = static_cast<std::uint8_t>(v);
  p[off + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::int32_t off, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::int32_t off, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) p[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, std::int32_t off, float v) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  put_u32(p, off, u);
}
std::uint8_t get_u8(const std::uint8_t* p, std::int32_t off) noexcept { return p[off]; }
std::uint16_t get_u16(const std::uint8_t* p, std::int32_t off) noexcept {
  return static_cast<std::uint16_t>(p[off] | (p[off + 1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p, std::int32_t off) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[off + i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p, std::int32_t off) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[off + i]) << (8 * i);
  return v;
}
float get_f32(const std::uint8_t* p, std::int32_t off) noexcept {
  const std::uint32_t u = get_u32(p, off);
  float v;
  std::memcpy(&v, &u, 4);
  return v;
}

// ---- messages ----------------------------------------------------------------
void pack_heartbeat(const Heartbeat& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.custom_mode);
  put_u8(p, 4, m.type);
  put_u8(p, 5, m.autopilot);
  put_u8(p, 6, m.base_mode);
  put_u8(p, 7, m.system_status);
  put_u8(p, 8, m.mavlink_version);
}
Heartbeat unpack_heartbeat(const std::uint8_t* p) noexcept {
  return Heartbeat{get_u32(p, 0), get_u8(p, 4), get_u8(p, 5), get_u8(p, 6), get_u8(p, 7), get_u8(p, 8)};
}

void pack_local_position_ned(const LocalPositionNed& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.time_boot_ms);
  const float v[6] = {m.x, m.y, m.z, m.vx, m.vy, m.vz};
  for (int i = 0; i < 6; ++i) put_f32(p, 4 + 4 * i, v[i]);
}
LocalPositionNed unpack_local_position_ned(const std::uint8_t* p) noexcept {
  return LocalPositionNed{get_u32(p, 0),  get_f32(p, 4),  get_f32(p, 8), get_f32(p, 12),
                          get_f32(p, 16), get_f32(p, 20), get_f32(p, 24)};
}

void pack_set_position_target_local_ned(const SetPositionTargetLocalNed& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.time_boot_ms);
  const float v[11] = {m.x, m.y, m.z, m.vx, m.vy, m.vz, m.afx, m.afy, m.afz, m.yaw, m.yaw_rate};
  for (int i = 0; i < 11; ++i) put_f32(p, 4 + 4 * i, v[i]);
  put_u16(p, 48, m.type_mask);
  put_u8(p, 50, m.target_system);
  put_u8(p, 51, m.target_component);
  put_u8(p, 52, m.coordinate_frame);
}
SetPositionTargetLocalNed unpack_set_position_target_local_ned(const std::uint8_t* p) noexcept {
  SetPositionTargetLocalNed m{};
  m.time_boot_ms = get_u32(p, 0);
  float* v[11] = {&m.x, &m.y, &m.z, &m.vx, &m.vy, &m.vz, &m.afx, &m.afy, &m.afz, &m.yaw, &m.yaw_rate};
  for (int i = 0; i < 11; ++i) *v[i] = get_f32(p, 4 + 4 * i);
  m.type_mask = get_u16(p, 48);
  m.target_system = get_u8(p, 50);
  m.target_component = get_u8(p, 51);
  m.coordinate_frame = get_u8(p, 52);
  return m;
}

void pack_gps_global_origin(const GpsGlobalOrigin& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, static_cast<std::uint32_t>(m.latitude));
  put_u32(p, 4, static_cast<std::uint32_t>(m.longitude));
  put_u32(p, 8, static_cast<std::uint32_t>(m.altitude));
  put_u64(p, 12, m.time_usec);
}
GpsGlobalOrigin unpack_gps_global_origin(const std::uint8_t* p) noexcept {
  return GpsGlobalOrigin{static_cast<std::int32_t>(get_u32(p, 0)), static_cast<std::int32_t>(get_u32(p, 4)),
                         static_cast<std::int32_t>(get_u32(p, 8)), get_u64(p, 12)};
}

void pack_sar_observation(const SarObservation& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.obs_id);
  put_u32(p, 4, static_cast<std::uint32_t>(m.cell));
  put_u32(p, 8, m.detected);
  put_u32(p, 12, m.injured);
  put_f32(p, 16, m.time_min);
  put_f32(p, 20, m.explored_fraction);
  put_u8(p, 24, m.target_system);
  put_u8(p, 25, m.target_component);
  put_u8(p, 26, m.kind);
}
SarObservation unpack_sar_observation(const std::uint8_t* p) noexcept {
  SarObservation m{get_u32(p, 0),  static_cast<std::int32_t>(get_u32(p, 4)), get_u32(p, 8), get_u32(p, 12),
                   get_f32(p, 16), get_f32(p, 20), get_u8(p, 26)};
  m.target_system = get_u8(p, 24);
  m.target_component = get_u8(p, 25);
  return m;
}

void pack_sar_decision(const SarDecision& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.obs_id);
  put_u32(p, 4, static_cast<std::uint32_t>(m.cell));
  put_f32(p, 8, m.expected_cost);
  put_f32(p, 12, m.remaining_expected);
  put_u32(p, 16, m.iterations);
  put_u32(p, 20, m.decide_us);
  put_u8(p, 24, m.target_system);
  put_u8(p, 25, m.target_component);
  put_u8(p, 26, m.kind);
  put_u8(p, 27, m.status);
}
SarDecision unpack_sar_decision(const std::uint8_t* p) noexcept {
  SarDecision m{get_u32(p, 0),  static_cast<std::int32_t>(get_u32(p, 4)), get_f32(p, 8), get_f32(p, 12),
                get_u32(p, 16), get_u32(p, 20), get_u8(p, 26), get_u8(p, 27)};
  m.target_system = get_u8(p, 24);
  m.target_component = get_u8(p, 25);
  return m;
}

void pack_sar_pack_begin(const SarPackBegin& m, std::uint8_t* p) noexcept {
  put_u64(p, 0, m.seed);
  put_u32(p, 8, m.size);
  put_u32(p, 12, m.crc32);
  put_u32(p, 16, m.plan_iters);
  put_u32(p, 20, m.update_iters);
  put_u8(p, 24, m.target_system);
  put_u8(p, 25, m.target_component);
  put_u8(p, 26, m.strategy);
}
SarPackBegin unpack_sar_pack_begin(const std::uint8_t* p) noexcept {
  SarPackBegin m{get_u64(p, 0), get_u32(p, 8), get_u32(p, 12), get_u32(p, 16), get_u32(p, 20), get_u8(p, 26)};
  m.target_system = get_u8(p, 24);
  m.target_component = get_u8(p, 25);
  return m;
}
bool same_session(const SarPackBegin& a, const SarPackBegin& b) noexcept {
  // Field by field (the struct has padding after the u8s); the addressing
  // fields are not part of the session.
  return a.seed == b.seed && a.size == b.size && a.crc32 == b.crc32 && a.plan_iters == b.plan_iters &&
         a.update_iters == b.update_iters && a.strategy == b.strategy;
}

void pack_sar_pack_chunk(const SarPackChunk& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.crc32);
  put_u32(p, 4, m.chunk);
  put_u8(p, 8, m.target_system);
  put_u8(p, 9, m.target_component);
  put_u8(p, 10, m.len);
  std::memcpy(p + 11, m.data, kChunkData);
}
void unpack_sar_pack_chunk(const std::uint8_t* p, SarPackChunk* m) noexcept {
  m->crc32 = get_u32(p, 0);
  m->chunk = get_u32(p, 4);
  m->target_system = get_u8(p, 8);
  m->target_component = get_u8(p, 9);
  m->len = get_u8(p, 10);
  std::memcpy(m->data, p + 11, kChunkData);
}

void pack_sar_pack_ack(const SarPackAck& m, std::uint8_t* p) noexcept {
  put_u32(p, 0, m.crc32);
  put_u32(p, 4, m.next_missing);
  put_u32(p, 8, m.bitmap);
  put_u32(p, 12, m.acked);
  put_u32(p, 16, m.observations);
  put_u8(p, 20, m.target_system);
  put_u8(p, 21, m.target_component);
  put_u8(p, 22, m.state);
  put_u8(p, 23, m.init_status);
}
SarPackAck unpack_sar_pack_ack(const std::uint8_t* p) noexcept {
  SarPackAck m{get_u32(p, 0), get_u32(p, 4), get_u32(p, 8), get_u32(p, 12), get_u32(p, 16), get_u8(p, 22),
               get_u8(p, 23)};
  m.target_system = get_u8(p, 20);
  m.target_component = get_u8(p, 21);
  return m;
}

}  // namespace sarrt_hil
