// hil/device/mavlink.hpp: MAVLink v2 framing for the sarrt link (device side).
//
// Our own small, table-driven implementation (no MAVLink C library is
// packaged on Debian): 0xFD frames, CRC-16/MCRF4XX (the X.25 CRC MAVLink
// calls crc_accumulate) seeded with 0xFFFF over bytes 1..9+len and then the
// message's CRC_EXTRA, 8-bit sequence numbers, payload zero-truncation on
// send and zero-extension on receive (MAVLink v2 rule). Signed frames
// (incompat flag 0x01) are length-checked and skipped, never trusted.
//
// Messages: four of the common dialect (HEARTBEAT 0, LOCAL_POSITION_NED 32,
// MISSION_ITEM_INT 73 (table only), SET_POSITION_TARGET_LOCAL_NED 84) and
// the sarrt dialect 52500..52504 (hil/README.md documents the fields). The
// CRC_EXTRA values of the table are recomputed from the field definitions in
// the tests (hil/tests/test_hil_mavlink.cpp) and, for the common messages,
// checked against the values the MAVLink spec publishes.
//
// Device rules: no heap, no exceptions, fixed buffers; every function is
// noexcept and does not allocate.
#pragma once
#include <cstddef>
#include <cstdint>

namespace sarrt_hil {

inline constexpr std::uint8_t kStx = 0xFD;
inline constexpr std::int32_t kHeaderLen = 10;    ///< STX..msgid
inline constexpr std::int32_t kMaxPayload = 255;
inline constexpr std::int32_t kSignatureLen = 13;
inline constexpr std::int32_t kMaxFrame = kHeaderLen + kMaxPayload + 2 + kSignatureLen;  ///< 280

/// Message ids.
enum MsgId : std::uint32_t {
  kMsgHeartbeat = 0,
  kMsgLocalPositionNed = 32,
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
/// swallows the valid frame that follows it. Counters for diagnostics.
class Decoder {
 public:
  /// Appends up to n bytes; returns how many were taken (the rest must be
  /// pushed again after poll() made room). O(n).
  std::int32_t push(const std::uint8_t* p, std::int32_t n) noexcept;
  /// Extracts the next valid frame into *f; false when more bytes are needed.
  bool poll(Frame* f) noexcept;

  std::uint32_t frames_ok = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t unknown_msgs = 0;
  std::uint32_t bytes_skipped = 0;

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
};
inline constexpr std::int32_t kSarObservationLen = 25;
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
};
inline constexpr std::int32_t kSarDecisionLen = 26;
void pack_sar_decision(const SarDecision& m, std::uint8_t* p) noexcept;
SarDecision unpack_sar_decision(const std::uint8_t* p) noexcept;

/// SAR_PACK_BEGIN (52502): starts (or restarts) a mission.
struct SarPackBegin {
  std::uint64_t seed;          ///< planner seed
  std::uint32_t size;          ///< pack bytes
  std::uint32_t crc32;         ///< sarrt::crc32 of the whole pack
  std::uint32_t plan_iters;    ///< MCTS iterations per decision
  std::uint32_t update_iters;  ///< factorizations per part per update (0: no update)
  std::uint8_t strategy;       ///< sarrt::Strategy
};
inline constexpr std::int32_t kSarPackBeginLen = 25;
void pack_sar_pack_begin(const SarPackBegin& m, std::uint8_t* p) noexcept;
SarPackBegin unpack_sar_pack_begin(const std::uint8_t* p) noexcept;

/// SAR_PACK_CHUNK (52503): len bytes of the pack at offset.
inline constexpr std::int32_t kChunkData = 240;
struct SarPackChunk {
  std::uint32_t offset;
  std::uint8_t len;
  std::uint8_t data[kChunkData];
};
inline constexpr std::int32_t kSarPackChunkLen = 245;
void pack_sar_pack_chunk(const SarPackChunk& m, std::uint8_t* p) noexcept;
void unpack_sar_pack_chunk(const std::uint8_t* p, SarPackChunk* m) noexcept;

/// SAR_PACK_ACK (52504): received = bytes in order so far; state 0 receiving,
/// 1 initialized (ready for observations), 2 failed (init_status says why).
struct SarPackAck {
  std::uint32_t received;
  std::uint32_t crc32;
  std::uint8_t state;
  std::uint8_t init_status;
};
inline constexpr std::int32_t kSarPackAckLen = 10;
void pack_sar_pack_ack(const SarPackAck& m, std::uint8_t* p) noexcept;
SarPackAck unpack_sar_pack_ack(const std::uint8_t* p) noexcept;

}  // namespace sarrt_hil
