// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/device/mavlink.hpp: MAVLink v2 framing for the sarrt link (device side).
//
// Our own small, table-driven implementation (no MAVLink C library is
// packaged on Debian): 0xFD frames, CRC-16/MCRF4XX (the X.25 CRC MAVLink
// calls crc_accumulate) seeded with 0xFFFF over bytes 1..9+len and then the
// message's CRC_EXTRA, 8-bit sequence numbers, payload zero-truncation on
// send and zero-extension on receive (MAVLink v2 rule). Signed frames
// (incompat flag 0x01) are length-checked and skipped, never trusted.
//
// Messages: five of the common dialect (HEARTBEAT 0, LOCAL_POSITION_NED 32,
// GPS_GLOBAL_ORIGIN 49, MISSION_ITEM_INT 73 (table only),
// SET_POSITION_TARGET_LOCAL_NED 84) and the sarrt dialect 52500..52504
// (hil/mavlink/sarrt.xml, docs/link-protocol.md). The layouts and CRC_EXTRA
// values of the table are recomputed from sarrt.xml in the tests
// (hil/tests/test_hil_mavlink.cpp) and, for the common messages, checked
// against the values the MAVLink spec publishes.
//
// Device rules: no heap, no exceptions, fixed buffers; every function is
// noexcept and does not allocate.
#pragma once
#include <cstddef>
#include <cstdint>

namespace sarrt_hil {

inline constexpr std::uint8_t kStx = 0xFD;
inline constexpr std::uint8_t kStxV1 = 0xFE;  ///< MAVLink v1 (recognised, counted, skipped)
inline constexpr std::int32_t kHeaderLen = 10;    ///< STX..msgid
inline constexpr std::int32_t kMaxPayload = 255;
inline constexpr std::int32_t kSignatureLen = 13;
inline constexpr std::int32_t kMaxFrame = kHeaderLen + kMaxPayload + 2 + kSignatureLen;  ///< 280

/// Message ids.
enum MsgId : std::uint32_t {
  kMsgHeartbeat = 0,
  kMsgLocalPositionNed = 32,
  kMsgGpsGlobalOrigin = 49,
  kMsgMissionItemInt = 73,
  kMsgSetPositionTargetLocalNed = 84,
  kMsgSarObservation = 52500,  ///< harness -> node: one action's result (exactly once by obs_id)
  kMsgSarDecision = 52501,     ///< node -> harness: the next action, answers obs_id
  kMsgSarPackBegin = 52502,    ///< harness -> node: pack size, CRC-32, run options
  kMsgSarPackChunk = 52503,    ///< harness -> node: pack bytes at an offset
  kMsgSarPackAck = 52504,      ///< node -> harness: bytes received / init status
};

/// One table entry: id, CRC_EXTRA, full (untruncated) payload length.
struct MsgInfo {
  std::uint32_t id;
  std::uint8_t crc_extra;
  std::uint8_t len;
};

/// The table entry of `id`, or nullptr for an unknown message. O(table).
const MsgInfo* msg_info(std::uint32_t id) noexcept;
/// Number of entries and the i-th entry (for tests).
std::int32_t msg_table_size() noexcept;
const MsgInfo& msg_table_entry(std::int32_t i) noexcept;

/// CRC-16/MCRF4XX: accumulate one byte / a buffer into crc (start 0xFFFF).
std::uint16_t crc_accumulate(std::uint8_t b, std::uint16_t crc) noexcept;
std::uint16_t crc_accumulate(const std::uint8_t* p, std::size_t n, std::uint16_t crc) noexcept;

/// A decoded frame: payload zero-extended to the message's full length.
struct Frame {
  std::uint8_t compat;     ///< compat flags as received (incompat flags are always 0)
  std::uint8_t seq;
  std::uint8_t sysid;
  std::uint8_t compid;
  std::uint32_t msgid;
  std::uint8_t len;        ///< bytes on the wire (after truncation)
  std::uint8_t payload[kMaxPayload];
};

/// Encodes a frame into out (>= kMaxFrame bytes); payload has the message's
/// full length (trailing zeros are truncated, at least one byte kept).
/// Returns the frame length, or 0 for an unknown msgid. O(len).
std::int32_t encode_frame(std::uint32_t msgid, std::uint8_t seq, std::uint8_t sysid, std::uint8_t compid,
                          const std::uint8_t* payload, std::uint8_t* out) noexcept;

/// Streaming decoder with a fixed buffer. push() bytes, then poll() frames.
/// Resynchronises byte by byte: a frame with a bad CRC, an unknown msgid or
/// an over-long payload loses only its STX byte, so a truncated frame never
/// swallows the valid frame that follows it. MAVLink v1 frames (0xFE) and
/// signed v2 frames are recognised, skipped whole (never trusted) and
/// counted. Counters for diagnostics.
class Decoder {
 public:
  /// Appends up to n bytes (an unsigned count: no negative length can reach
  /// the copy); returns how many were taken (at most the free room; the rest
  /// must be pushed again after poll() made room). O(n).
  std::size_t push(const std::uint8_t* p, std::size_t n) noexcept;
  /// Extracts the next valid frame into *f; false when more bytes are needed.
  bool poll(Frame* f) noexcept;
  /// Bytes taken by push() and not yet consumed by poll(): every byte pushed
  /// is, at any time, in a returned frame, counted in bytes_skipped, or here.
  std::int32_t buffered() const noexcept { return n_; }

  std::uint32_t frames_ok = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t unknown_msgs = 0;
  std::uint32_t bytes_skipped = 0;
  std::uint32_t v1_frames = 0;      ///< MAVLink v1 frames (STX 0xFE) with a valid length, skipped
  std::uint32_t signed_frames = 0;  ///< signed v2 frames (incompat 0x01) with a valid CRC, skipped

 private:
  void drop(std::int32_t k) noexcept;
  std::uint8_t buf_[2 * kMaxFrame];
  std::int32_t n_ = 0;
};

// ---- little-endian field access -------------------------------------------
void put_u8(std::uint8_t* p, std::int32_t off, std::uint8_t v) noexcept;
void put_u16(std::uint8_t* p, std::int32_t off, std::uint16_t v) noexcept;
void put_u32(std::uint8_t* p, std::int32_t off, std::uint32_t v) noexcept;
void put_u64(std::uint8_t* p, std::int32_t off, std::uint64_t v) noexcept;
void put_f32(std::uint8_t* p, std::int32_t off, float v) noexcept;
std::uint8_t get_u8(const std::uint8_t* p, std::int32_t off) noexcept;
std::uint16_t get_u16(const std::uint8_t* p, std::int32_t off) noexcept;
std::uint32_t get_u32(const std::uint8_t* p, std::int32_t off) noexcept;
std::uint64_t get_u64(const std::uint8_t* p, std::int32_t off) noexcept;
float get_f32(const std::uint8_t* p, std::int32_t off) noexcept;

// ---- messages (wire order: fields sorted by type size, MAVLink rule) -------

/// HEARTBEAT (0): custom_mode u32, type, autopilot, base_mode, system_status, mavlink_version.
struct Heartbeat {
  std::uint32_t custom_mode;
  std::uint8_t type, autopilot, base_mode, system_status, mavlink_version;
};
void pack_heartbeat(const Heartbeat& m, std::uint8_t* p) noexcept;
Heartbeat unpack_heartbeat(const std::uint8_t* p) noexcept;

/// LOCAL_POSITION_NED (32): time_boot_ms, x, y, z, vx, vy, vz (m, m/s; x north, y east, z down).
struct LocalPositionNed {
  std::uint32_t time_boot_ms;
  float x, y, z, vx, vy, vz;
};
void pack_local_position_ned(const LocalPositionNed& m, std::uint8_t* p) noexcept;
LocalPositionNed unpack_local_position_ned(const std::uint8_t* p) noexcept;

/// SET_POSITION_TARGET_LOCAL_NED (84): the commanded cell centre.
struct SetPositionTargetLocalNed {
  std::uint32_t time_boot_ms;
  float x, y, z, vx, vy, vz, afx, afy, afz, yaw, yaw_rate;
  std::uint16_t type_mask;
  std::uint8_t target_system, target_component, coordinate_frame;
};
void pack_set_position_target_local_ned(const SetPositionTargetLocalNed& m, std::uint8_t* p) noexcept;
SetPositionTargetLocalNed unpack_set_position_target_local_ned(const std::uint8_t* p) noexcept;

/// GPS_GLOBAL_ORIGIN (49): the vehicle's local (EKF) origin, WGS84.
struct GpsGlobalOrigin {
  std::int32_t latitude;   ///< degE7
  std::int32_t longitude;  ///< degE7
  std::int32_t altitude;   ///< mm (MSL)
  std::uint64_t time_usec; ///< extension
};
void pack_gps_global_origin(const GpsGlobalOrigin& m, std::uint8_t* p) noexcept;
GpsGlobalOrigin unpack_gps_global_origin(const std::uint8_t* p) noexcept;

// The sarrt dialect (hil/mavlink/sarrt.xml). Every message carries
// target_system / target_component (0 = broadcast); a receiver ignores (and
// counts) a message addressed to another system or component.

/// SAR_OBSERVATION (52500). kind: 0 explored the cell, 1 flew through it
/// (counts 0), 2 start (no action yet: asks for the first decision).
struct SarObservation {
  std::uint32_t obs_id;       ///< 0 for the start, then 1, 2, ... (one per action)
  std::int32_t cell;
  std::uint32_t detected;     ///< n_c
  std::uint32_t injured;      ///< m_c
  float time_min;             ///< mission clock at the end of the action (minutes)
  float explored_fraction;    ///< (0, 1]
  std::uint8_t kind;
  std::uint8_t target_system = 0, target_component = 0;
};
inline constexpr std::int32_t kSarObservationLen = 27;
void pack_sar_observation(const SarObservation& m, std::uint8_t* p) noexcept;
SarObservation unpack_sar_observation(const std::uint8_t* p) noexcept;

/// SAR_DECISION (52501): the action planned after observation obs_id.
struct SarDecision {
  std::uint32_t obs_id;
  std::int32_t cell;
  float expected_cost;        ///< person-minutes (plan's expected cost)
  float remaining_expected;   ///< R = sum mu_c over unexplored cells
  std::uint32_t iterations;   ///< planner iterations
  std::uint32_t decide_us;    ///< wall time of update + plan (microseconds; 0 if no clock)
  std::uint8_t kind;          ///< sarrt::ActionKind
  std::uint8_t status;        ///< sarrt::Status of the step (0 ok)
  std::uint8_t target_system = 0, target_component = 0;
};
inline constexpr std::int32_t kSarDecisionLen = 28;
void pack_sar_decision(const SarDecision& m, std::uint8_t* p) noexcept;
SarDecision unpack_sar_decision(const std::uint8_t* p) noexcept;

/// SAR_PACK_BEGIN (52502): starts (or resumes) a mission's pack session.
/// Two BEGINs are the same session when every field is equal (compared
/// field by field, never over padding).
struct SarPackBegin {
  std::uint64_t seed;          ///< planner seed
  std::uint32_t size;          ///< pack bytes
  std::uint32_t crc32;         ///< sarrt::crc32 of the whole pack (the session id)
  std::uint32_t plan_iters;    ///< MCTS iterations per decision (bounded by the node's limit)
  std::uint32_t update_iters;  ///< factorizations per part per update (0: no update; bounded)
  std::uint8_t strategy;       ///< sarrt::Strategy
  std::uint8_t target_system = 0, target_component = 0;
};
inline constexpr std::int32_t kSarPackBeginLen = 27;
void pack_sar_pack_begin(const SarPackBegin& m, std::uint8_t* p) noexcept;
SarPackBegin unpack_sar_pack_begin(const std::uint8_t* p) noexcept;
bool same_session(const SarPackBegin& a, const SarPackBegin& b) noexcept;

/// SAR_PACK_CHUNK (52503): chunk `chunk` (bytes [chunk*240, +len)) of the
/// pack whose CRC-32 is crc32 (chunks of another session are ignored).
inline constexpr std::int32_t kChunkData = 240;
struct SarPackChunk {
  std::uint32_t crc32;
  std::uint32_t chunk;
  std::uint8_t len;
  std::uint8_t target_system, target_component;
  std::uint8_t data[kChunkData];
};
inline constexpr std::int32_t kSarPackChunkLen = 251;
void pack_sar_pack_chunk(const SarPackChunk& m, std::uint8_t* p) noexcept;
void unpack_sar_pack_chunk(const std::uint8_t* p, SarPackChunk* m) noexcept;

/// SAR_PACK_ACK (52504): a selective ACK of session crc32. next_missing:
/// every chunk below it is held; bitmap bit k: chunk next_missing + 1 + k is
/// held; acked: the chunk whose arrival this ACK answers (0xFFFFFFFF: it
/// answers a BEGIN), so the sender can tell a stale or duplicate ACK and
/// measure the round trip; observations: observation ids the node holds
/// (the next id it expects; a restarted node replayed its journal to it).
/// state 0 receiving, 1 initialized (ready for observations), 2 refused
/// (init_status says why).
struct SarPackAck {
  std::uint32_t crc32;
  std::uint32_t next_missing;
  std::uint32_t bitmap;
  std::uint32_t acked;
  std::uint32_t observations;
  std::uint8_t state;
  std::uint8_t init_status;
  std::uint8_t target_system = 0, target_component = 0;
};
inline constexpr std::int32_t kSarPackAckLen = 24;
inline constexpr std::uint32_t kAckOfBegin = 0xFFFFFFFFu;
void pack_sar_pack_ack(const SarPackAck& m, std::uint8_t* p) noexcept;
SarPackAck unpack_sar_pack_ack(const std::uint8_t* p) noexcept;

/// Common MAVLink ids used by the link (minimal.xml).
inline constexpr std::uint8_t kCompAutopilot1 = 1;         ///< MAV_COMP_ID_AUTOPILOT1
inline constexpr std::uint8_t kCompMissionPlanner = 190;   ///< MAV_COMP_ID_MISSIONPLANNER
inline constexpr std::uint8_t kCompOnboardComputer = 191;  ///< MAV_COMP_ID_ONBOARD_COMPUTER
inline constexpr std::uint8_t kTypeQuadrotor = 2;          ///< MAV_TYPE_QUADROTOR
inline constexpr std::uint8_t kTypeOnboardController = 18; ///< MAV_TYPE_ONBOARD_CONTROLLER
inline constexpr std::uint8_t kAutopilotPx4 = 12;          ///< MAV_AUTOPILOT_PX4
inline constexpr std::uint8_t kAutopilotInvalid = 8;       ///< MAV_AUTOPILOT_INVALID
inline constexpr std::uint8_t kStateBoot = 1;              ///< MAV_STATE_BOOT (the node replays its journal)
inline constexpr std::uint8_t kStateStandby = 3;           ///< MAV_STATE_STANDBY (no mission)
inline constexpr std::uint8_t kStateActive = 4;            ///< MAV_STATE_ACTIVE (a mission is ready)

/// True if a message with these target fields is for (sysid, compid):
/// target 0 is a broadcast.
inline bool addressed_to(std::uint8_t target_system, std::uint8_t target_component, std::uint8_t sysid,
                         std::uint8_t compid) noexcept {
  return (target_system == 0 || target_system == sysid) && (target_component == 0 || target_component == compid);
}

}  // namespace sarrt_hil
