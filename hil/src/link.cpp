// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Harness side of the link (see link.hpp).
#include "link.hpp"

#include "transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <cstring>
#include <filesystem>

namespace sarrt_hil {

using sarrt_host::Error;

std::uint64_t steady_ms() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}

std::int32_t MemStream::read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept {
  std::unique_lock<std::mutex> lk(in_->mu);
  in_->cv.wait_for(lk, std::chrono::milliseconds(timeout_ms), [&] { return !in_->q.empty() || in_->closed; });
  if (in_->q.empty()) return in_->closed ? -1 : 0;
  std::int32_t n = 0;
  while (n < max && !in_->q.empty()) {
    dst[n++] = in_->q.front();
    in_->q.pop_front();
  }
  return n;
}

std::int32_t MemStream::write(const std::uint8_t* src, std::int32_t n) noexcept {
  {
    std::lock_guard<std::mutex> lk(out_->mu);
    if (out_->closed) return -1;
    out_->q.insert(out_->q.end(), src, src + n);
  }
  out_->cv.notify_all();
  return n;
}

void MemStream::close() {
  for (auto* q : {in_.get(), out_.get()}) {
    std::lock_guard<std::mutex> lk(q->mu);
    q->closed = true;
    q->cv.notify_all();
  }
}

std::int32_t FaultyStream::write(const std::uint8_t* src, std::int32_t n) noexcept {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto deliver_held = [&]() {
    if (!held_.empty()) {
      in_.write(held_.data(), static_cast<std::int32_t>(held_.size()));
      held_.clear();
    }
  };
  if (outage_left_ > 0) {
    --outage_left_;
    ++faults;
    return n;
  }
  if (U(rng_) < f_.outage) {
    outage_left_ = f_.outage_frames - 1;
    ++faults;
    return n;
  }
  if (U(rng_) < f_.drop) {
    ++faults;
    return n;
  }
  std::vector<std::uint8_t> b(src, src + n);
  if (U(rng_) < f_.corrupt) {
    ++faults;
    b[std::uniform_int_distribution<size_t>(0, b.size() - 1)(rng_)] ^=
        static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng_));
  }
  if (U(rng_) < f_.truncate && b.size() > 1) {
    ++faults;
    b.resize(std::uniform_int_distribution<size_t>(1, b.size() - 1)(rng_));
  }
  if (U(rng_) < f_.reorder && held_.empty()) {
    ++faults;
    held_ = b;  // delivered after the next frame
    return n;
  }
  in_.write(b.data(), static_cast<std::int32_t>(b.size()));
  if (U(rng_) < f_.duplicate) {
    ++faults;
    in_.write(b.data(), static_cast<std::int32_t>(b.size()));
  }
  deliver_held();
  return n;
}

NodeProcess::NodeProcess(const std::string& exe, const std::vector<std::string>& args) {
  int a[2], b[2];
  if (::pipe(a) != 0 || ::pipe(b) != 0) throw Error("pipe failed");
  pid_ = ::fork();
  if (pid_ < 0) throw Error("fork failed");
  if (pid_ == 0) {
    ::dup2(a[0], 0);
    ::dup2(b[1], 1);
    ::close(a[0]), ::close(a[1]), ::close(b[0]), ::close(b[1]);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    ::execvp(exe.c_str(), argv.data());  // a bare name (an emulator) is looked up in PATH
    ::_exit(127);
  }
  ::close(a[0]);
  ::close(b[1]);
  to_child_ = a[1];
  from_child_ = b[0];
  ::signal(SIGPIPE, SIG_IGN);
  stream_ = fd_transport(from_child_, to_child_, false, 0);
}

NodeProcess::~NodeProcess() {
  if (to_child_ >= 0) ::close(to_child_);  // EOF: the node loop returns
  if (from_child_ >= 0) ::close(from_child_);
  if (pid_ > 0) {
    // sar-node exits on EOF; an emulated target (qemu-system-arm with the
    // node on its UART) never sees it: after 1 s it is terminated.
    int st = 0;
    for (int k = 0; k < 100; ++k) {
      if (::waitpid(pid_, &st, WNOHANG) == pid_) return;
      ::usleep(10000);
    }
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, &st, 0);
  }
}

std::vector<std::string> split_command(const std::string& cmd) { return shell_split(cmd); }

std::string default_node_path() {
  if (const char* e = std::getenv("SAR_NODE")) return e;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto p = self.parent_path() / "sar-node";
    if (std::filesystem::exists(p)) return p.string();
    const auto q = self.parent_path().parent_path() / "hil" / "sar-node";  // from tests/
    if (std::filesystem::exists(q)) return q.string();
  }
  return "sar-node";
}

LinkOptions link_identity(LinkOptions o, int sysid, int compid) {
  if (sysid < 1 || sysid > 255 || compid < 1 || compid > 255)
    throw Error("MAVLink ids must be 1..255 (sysid " + std::to_string(sysid) + ", compid " + std::to_string(compid) + ")");
  o.sysid = static_cast<std::uint8_t>(sysid);
  o.compid = static_cast<std::uint8_t>(compid);
  o.node_sysid = o.sysid;  // the node is a component of the vehicle's system
  return o;
}

std::vector<std::string> node_identity_args(const LinkOptions& o) {
  const LinkOptions d;
  if (o.sysid == d.sysid && o.compid == d.compid && o.node_sysid == d.node_sysid && o.node_compid == d.node_compid)
    return {};
  return {"--sysid",      std::to_string(o.node_sysid), "--compid",     std::to_string(o.node_compid),
          "--autopilot-compid", std::to_string(o.compid), "--peer-sysid", std::to_string(o.sysid),
          "--peer-compid", std::to_string(o.compid)};
}

LinkBrain::LinkBrain(ByteStream& io, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg,
                     std::uint32_t retry_ms, std::uint32_t give_up_ms)
    : LinkBrain(io, pack, cfg, [&] {
        LinkOptions o;
        o.retry_ms = retry_ms;
        o.give_up_ms = give_up_ms;
        return o;
      }()) {}

LinkBrain::LinkBrain(ByteStream& io, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg,
                     const LinkOptions& opt)
    : io_(io), opt_(opt), scratch_(std::make_unique<sarrt::PackScratch>()) {
  if (sarrt::validate_pack(pack.data(), pack.size, *scratch_, &view_) != sarrt::Status::kOk)
    throw Error("link: invalid pack");
  mission_ = view_.mission;
  if (std::isfinite(opt_.origin_lat) && std::isfinite(opt_.origin_lon))
    frame_ = local_frame(*mission_, opt_.origin_lat, opt_.origin_lon);
  transfer(pack, cfg);
}

// Sliding-window pack transfer (docs/link-protocol.md): BEGIN until it is
// answered (the answer says what the node already holds: resume), then up to
// `window` chunks in flight; selective ACKs name the chunk they answer, so a
// duplicate or stale ACK is recognised; a chunk is retransmitted when its
// timer (RTO = SRTT + 4 RTTVAR from Karn-filtered samples, RFC 6298) expires,
// or at once when three chunks sent after it were acknowledged (loss).
void LinkBrain::transfer(const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg) {
  const std::uint32_t crc = sarrt::crc32(pack.data(), pack.size);
  SarPackBegin b{cfg.seed, static_cast<std::uint32_t>(pack.size), crc, static_cast<std::uint32_t>(cfg.plan_iters),
                 static_cast<std::uint32_t>(cfg.update_iters), static_cast<std::uint8_t>(cfg.strategy)};
  b.target_system = opt_.node_sysid;
  b.target_component = opt_.node_compid;
  std::uint8_t begin[kMaxPayload] = {};
  pack_sar_pack_begin(b, begin);
  const std::uint8_t* bytes = reinterpret_cast<const std::uint8_t*>(pack.data());
  const std::uint32_t nchunks = static_cast<std::uint32_t>((pack.size + kChunkData - 1) / kChunkData);
  struct Chunk {
    bool acked = false;
    std::uint32_t sends = 0;
    std::uint64_t tx_no = 0;
    double sent_ms = 0;
  };
  std::vector<Chunk> ch(nchunks);
  std::uint64_t tx_counter = 0, max_acked_tx = 0;
  std::uint32_t n_acked = 0, in_flight = 0, next_new = 0;
  double srtt = 0, rttvar = 0, rto = opt_.retry_ms;
  bool have_rtt = false;
  auto now_ms = [] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  double min_rtt = 1e9;
  std::uint32_t covered_to = 0;  // chunks <= this: the latest ACKs say whether the node holds them
  auto sample = [&](double r) {
    min_rtt = std::min(min_rtt, r);
    if (!have_rtt) {
      srtt = r, rttvar = r / 2, have_rtt = true;
    } else {
      rttvar = 0.75 * rttvar + 0.25 * std::abs(srtt - r);
      srtt = 0.875 * srtt + 0.125 * r;
    }
    // Conservative timer (losses are mostly found by the three-later rule):
    // at least twice the smoothed RTT and 50 ms.
    rto = std::max({50.0, 2 * srtt, srtt + 4 * rttvar});
  };
  auto mark = [&](std::uint32_t k) {
    if (k >= nchunks || ch[k].acked) return;
    ch[k].acked = true;
    ++n_acked;
    if (ch[k].sends > 0 && in_flight > 0) --in_flight;
    max_acked_tx = std::max(max_acked_tx, ch[k].tx_no);
  };
  auto send_chunk = [&](std::uint32_t k) {
    SarPackChunk c{};
    c.crc32 = crc;
    c.chunk = k;
    c.target_system = opt_.node_sysid;
    c.target_component = opt_.node_compid;
    const std::size_t off = static_cast<std::size_t>(k) * kChunkData;
    c.len = static_cast<std::uint8_t>(std::min<std::size_t>(kChunkData, pack.size - off));
    std::memcpy(c.data, bytes + off, c.len);
    std::uint8_t q[kMaxPayload] = {};
    pack_sar_pack_chunk(c, q);
    if (ch[k].sends > 0) ++stats.chunks_retransmitted; else ++in_flight;
    ++ch[k].sends;
    ch[k].tx_no = ++tx_counter;
    ch[k].sent_ms = now_ms();
    ++stats.chunks_sent;
    stats.pack_bytes_sent += c.len;
    send(kMsgSarPackChunk, q);
  };
  double last_ack_ms = 0;
  // Handles one ACK; true when the session is ready.
  auto on_ack = [&](const SarPackAck& a) {
    ++stats.acks;
    last_ack_ms = now_ms();
    if (a.crc32 != crc) {
      ++stats.stale_acks;  // of another session
      return false;
    }
    if (a.state == 2)
      throw Error(std::string("node refused the pack: ") + sarrt::status_name(static_cast<sarrt::Status>(a.init_status)));
    if (a.state == 1) {
      node_observations_ = a.observations;
      return true;
    }
    if (a.acked != kAckOfBegin) {
      if (a.acked >= nchunks || ch[a.acked].acked) {
        ++stats.stale_acks;  // a duplicate: its chunk was already acknowledged
      } else {
        if (ch[a.acked].sends == 1) sample(now_ms() - ch[a.acked].sent_ms);  // Karn: only chunks sent once
        mark(a.acked);  // the node holds the chunk it names (also beyond the bitmap's 32)
      }
    }
    for (std::uint32_t k = 0; k < std::min(a.next_missing, nchunks); ++k) {
      if (ch[k].acked) continue;  // (linear only over what changes: cheap)
      mark(k);
    }
    for (std::uint32_t k = 0; k < 32; ++k)
      if ((a.bitmap >> k) & 1u) mark(a.next_missing + 1 + k);
    covered_to = std::max(covered_to, a.next_missing + 32);
    return false;
  };
  // 1. BEGIN until answered.
  const std::uint64_t start = steady_ms();
  std::uint64_t last_progress = start;
  bool begun = false;
  while (!begun) {
    send(kMsgSarPackBegin, begin);
    const double t0 = now_ms();
    Frame f;
    while (now_ms() - t0 < opt_.retry_ms) {
      if (!wait_frame(&f, opt_.retry_ms)) continue;
      if (f.msgid != kMsgSarPackAck) continue;
      const SarPackAck a = unpack_sar_pack_ack(f.payload);
      if (a.crc32 != crc) {
        ++stats.stale_acks;
        continue;
      }
      sample(now_ms() - t0);
      if (on_ack(a)) return;
      begun = true;
      break;
    }
    if (!begun) ++stats.retransmissions;
    if (steady_ms() - last_progress > opt_.give_up_ms) {
      std::string hint;
      if (other_node_sys_ >= 0)
        hint = " (a node heartbeats as " + std::to_string(other_node_sys_) + "/" + std::to_string(other_node_comp_) +
               ", the harness expects " + std::to_string(opt_.node_sysid) + "/" + std::to_string(opt_.node_compid) +
               ": give the node sar-hil's --sysid; hil/README.md, identity)";
      throw Error("link: no answer to SAR_PACK_BEGIN" + hint);
    }
  }
  while (next_new < nchunks && ch[next_new].acked) ++next_new;
  stats.resumed_from_chunk = next_new;
  // 2. The window.
  std::uint32_t lowest = next_new;  // lowest chunk not acked
  for (;;) {
    while (lowest < nchunks && ch[lowest].acked) ++lowest;
    const double t = now_ms();
    // Retransmit: timer expired (exponential back-off per chunk), or three
    // chunks sent after it were acknowledged (it was lost, not reordered),
    // or (RACK, RFC 8985) one sent after it was acknowledged and it has been
    // out for an RTT plus a reordering window of a quarter of the minimum
    // RTT: this finds the losses among the last chunks without a timer.
    const double rack_ms = have_rtt ? srtt + std::max({2.0, min_rtt / 4, 2 * rttvar}) : rto;
    for (std::uint32_t k = lowest; k < next_new; ++k) {
      Chunk& c = ch[k];
      if (c.acked || c.sends == 0) continue;
      // The ACK rules only where the last ACK's bitmap reaches (next_missing
      // + 32): further out, a chunk whose own ACK was lost would look lost.
      const bool covered = k <= covered_to;
      const bool lost = covered && (max_acked_tx >= c.tx_no + 3 || (max_acked_tx > c.tx_no && t - c.sent_ms >= rack_ms));
      // Back off only while the link is silent: an ACK heard since this
      // chunk was sent shows the link is alive (a lossy radio, not an outage).
      const double backoff = last_ack_ms > c.sent_ms ? 1.0 : static_cast<double>(1u << std::min<std::uint32_t>(c.sends - 1, 4));
      const bool expired = t - c.sent_ms >= rto * backoff;
      if (lost || expired) send_chunk(k);
    }
    while (next_new < nchunks && in_flight < opt_.window) {
      if (!ch[next_new].acked) send_chunk(next_new);
      ++next_new;
    }
    Frame f;
    // Block only when nothing new may be sent (window full or all sent).
    const bool can_send = next_new < nchunks && in_flight < opt_.window;
    const std::uint32_t wait = can_send ? 0u : static_cast<std::uint32_t>(std::max(1.0, std::min(rto / 4, 20.0)));
    bool any = false;
    while (wait_frame(&f, any ? 0 : wait)) {
      any = true;
      if (f.msgid != kMsgSarPackAck) continue;
      const std::uint32_t before = n_acked;
      if (on_ack(unpack_sar_pack_ack(f.payload))) {
        stats.srtt_ms = srtt;
        stats.rto_ms = rto;
        return;
      }
      if (n_acked != before) last_progress = steady_ms();
    }
    if (n_acked == nchunks && !any) {
      // Everything acknowledged but no "ready" yet (the node runs CRC + init,
      // or the ACK was lost): ask with a BEGIN now and then.
      if (now_ms() - ch[nchunks - 1].sent_ms > rto) {
        send(kMsgSarPackBegin, begin);
        ch[nchunks - 1].sent_ms = now_ms();
      }
    }
    if (steady_ms() - last_progress > opt_.give_up_ms) throw Error("link: pack transfer timed out");
  }
}

void LinkBrain::send(std::uint32_t msgid, const std::uint8_t* payload) {
  std::uint8_t frame[kMaxFrame];
  const std::int32_t n = encode_frame(msgid, seq_++, opt_.sysid, opt_.compid, payload, frame);
  ++stats.frames_out;
  stats.bytes_out += static_cast<std::uint64_t>(n);
  if (io_.write(frame, n) < 0) throw Error("link: node closed the stream");
  maybe_heartbeat();
}

void LinkBrain::maybe_heartbeat() {
  const std::uint64_t t = steady_ms();
  if (opt_.heartbeat_ms == 0 || (last_hb_ms_ != 0 && t - last_hb_ms_ < opt_.heartbeat_ms)) return;
  last_hb_ms_ = t;
  std::uint8_t p[kMaxPayload] = {};
  // The autopilot we emulate: a PX4 quadrotor, custom mode offboard (PX4 main mode 6), armed + guided, active.
  pack_heartbeat(Heartbeat{6u << 16, kTypeQuadrotor, kAutopilotPx4, 0x80 | 0x08 | 0x01, 4, 3}, p);
  std::uint8_t frame[kMaxFrame];
  const std::int32_t n = encode_frame(kMsgHeartbeat, seq_++, opt_.sysid, opt_.compid, p, frame);
  ++stats.frames_out;
  stats.bytes_out += static_cast<std::uint64_t>(n);
  if (io_.write(frame, n) < 0) throw Error("link: node closed the stream");
  if (std::isfinite(opt_.origin_lat) && std::isfinite(opt_.origin_lon)) {
    std::uint8_t q[kMaxPayload] = {};
    pack_gps_global_origin(GpsGlobalOrigin{static_cast<std::int32_t>(std::lround(opt_.origin_lat * 1e7)),
                                           static_cast<std::int32_t>(std::lround(opt_.origin_lon * 1e7)), 0, 0},
                           q);
    const std::int32_t m = encode_frame(kMsgGpsGlobalOrigin, seq_++, opt_.sysid, opt_.compid, q, frame);
    ++stats.frames_out;
    stats.bytes_out += static_cast<std::uint64_t>(m);
    if (io_.write(frame, m) < 0) throw Error("link: node closed the stream");
  }
}

bool LinkBrain::wait_frame(Frame* f, std::uint32_t timeout_ms) {
  for (;;) {
    if (!pending_.empty()) {
      const std::size_t k = dec_.push(pending_.data(), pending_.size());
      pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(k));
    }
    while (dec_.poll(f)) {
      ++stats.frames_in;
      if (f->sysid != opt_.node_sysid || f->compid != opt_.node_compid) {
        ++stats.foreign;  // another component (a GCS, the real autopilot): not our node
        if (f->msgid == kMsgHeartbeat && unpack_heartbeat(f->payload).type == kTypeOnboardController)
          other_node_sys_ = f->sysid, other_node_comp_ = f->compid;
        continue;
      }
      if (f->msgid == kMsgSetPositionTargetLocalNed) {
        const SetPositionTargetLocalNed t = unpack_set_position_target_local_ned(f->payload);
        if (addressed_to(t.target_system, t.target_component, opt_.sysid, opt_.compid)) {
          ++stats.setpoints_to_us;
          stats.last_setpoint_x = t.x, stats.last_setpoint_y = t.y;
        } else {
          ++stats.setpoints_elsewhere;
        }
      }
      std::uint8_t ts = 0, tc = 0;
      if (f->msgid == kMsgSarPackAck) ts = get_u8(f->payload, 20), tc = get_u8(f->payload, 21);
      if (f->msgid == kMsgSarDecision) ts = get_u8(f->payload, 24), tc = get_u8(f->payload, 25);
      if (!addressed_to(ts, tc, opt_.sysid, opt_.compid)) {
        ++stats.misaddressed;
        continue;
      }
      return true;
    }
    if (!pending_.empty()) continue;
    maybe_heartbeat();
    std::uint8_t buf[512];
    const std::int32_t n = io_.read(buf, sizeof(buf), timeout_ms);
    if (n < 0) throw Error("link: node closed the stream");
    if (n == 0) return false;
    pending_.insert(pending_.end(), buf, buf + n);
  }
}

SarDecision LinkBrain::exchange(const SarObservation& obs0) {
  SarObservation obs = obs0;
  obs.target_system = opt_.node_sysid;
  obs.target_component = opt_.node_compid;
  std::uint8_t p[kMaxPayload] = {};
  pack_sar_observation(obs, p);
  std::uint8_t pos[kMaxPayload] = {};
  LocalPositionNed lp{};
  lp.time_boot_ms = static_cast<std::uint32_t>(obs.time_min * 60000.0f);
  float gn = 0, ge = 0;
  cell_to_ned(*mission_, obs.cell, &gn, &ge);
  lattice_to_local(frame_, gn, ge, &lp.x, &lp.y);
  lp.z = -50.0f;
  pack_local_position_ned(lp, pos);
  const std::uint64_t start = steady_ms();
  auto now = [] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  const double w0 = now();
  double last_hb = -1;
  std::uint32_t hbs = 0;
  for (;;) {
    send(kMsgLocalPositionNed, pos);
    send(kMsgSarObservation, p);
    const std::uint64_t t0 = steady_ms();
    Frame f;
    // The node may take a while (update + plan): the retry timer runs from
    // the last frame heard (the node heartbeats while it computes), so a
    // busy node is not flooded.
    std::uint64_t heard = t0;
    while (steady_ms() - heard < opt_.retry_ms) {
      if (!wait_frame(&f, opt_.retry_ms)) continue;
      heard = steady_ms();
      if (f.msgid == kMsgHeartbeat) {
        const Heartbeat hb = unpack_heartbeat(f.payload);
        const double t = now();
        ++hbs;
        ++stats.node_heartbeats;
        if (last_hb >= 0) stats.max_heartbeat_gap_ms = std::max(stats.max_heartbeat_gap_ms, t - last_hb);
        last_hb = t;
        if (hb.system_status == kStateBoot && node_state_ != kStateBoot) ++stats.node_resets_seen;
        if (hb.system_status == kStateActive && node_state_ == kStateBoot) stats.held_after_resets.push_back(hb.custom_mode);
        node_state_ = hb.system_status;
        continue;
      }
      if (f.msgid != kMsgSarDecision) continue;
      const SarDecision d = unpack_sar_decision(f.payload);
      if (d.obs_id != obs.obs_id) {
        ++stats.stale;  // a late duplicate of an older decision
        continue;
      }
      const double wait = now() - w0;
      if (wait > stats.longest_wait_ms) stats.longest_wait_ms = wait, stats.heartbeats_in_longest_wait = hbs;
      return d;
    }
    ++stats.retransmissions;
    if (steady_ms() - start > opt_.give_up_ms) throw Error("link: no decision for observation " + std::to_string(obs.obs_id));
  }
}

NodeConnection connect_node(const std::vector<std::string>& node_argv, const std::string& kind, int port) {
  if (node_argv.empty()) throw Error("empty node command");
  NodeConnection c;
  std::vector<std::string> args(node_argv.begin() + 1, node_argv.end());
  const std::string addr = "127.0.0.1:" + std::to_string(port);
  if (kind == "pipe") {
    c.proc = std::make_unique<NodeProcess>(node_argv[0], args);
  } else if (kind == "udp") {
    args.insert(args.end(), {"--link", "udpin:" + addr});
    c.proc = std::make_unique<NodeProcess>(node_argv[0], args);
    c.io = open_transport("udp:" + addr);
  } else if (kind == "tcp") {
    args.insert(args.end(), {"--link", "tcpin:" + addr});
    c.proc = std::make_unique<NodeProcess>(node_argv[0], args);
    c.io = open_transport("tcp:" + addr);
  } else if (kind.rfind("pty:", 0) == 0) {
    const std::string baud = kind.substr(4);
    const std::string path = "/tmp/sarrt-pty-" + std::to_string(::getpid()) + "-" + std::to_string(port);
    c.io = open_transport("ptymaster:" + path + ":" + baud);
    args.insert(args.end(), {"--link", "pty:" + path + ":" + baud});
    c.proc = std::make_unique<NodeProcess>(node_argv[0], args);
  } else {
    throw Error("unknown link transport '" + kind + "' (pipe, udp, tcp, pty:BAUD)");
  }
  return c;
}

RestartingLinkBrain::RestartingLinkBrain(Start start, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg,
                                         const LinkOptions& opt, int max_restarts)
    : start_(std::move(start)), pack_(pack), cfg_(cfg), opt_(opt), max_restarts_(max_restarts) {
  for (;;) {
    try {
      connect();
      return;
    } catch (const Error&) {
      if (++restarts > max_restarts_) throw;
    }
  }
}

void RestartingLinkBrain::connect() {
  link_.reset();
  proc_.reset();  // reaps a dead node (or ends a live one)
  pid_.store(-1);
  proc_ = start_();
  pid_.store(proc_->pid());
  link_ = std::make_unique<LinkBrain>(proc_->stream(), pack_, cfg_, opt_);
  pack_chunks_sent += link_->stats.chunks_sent;
  held_at_restart.push_back(link_->node_observations());
}

SarDecision RestartingLinkBrain::exchange(const SarObservation& obs) {
  if (before_exchange) before_exchange(obs.obs_id, pid_.load());
  for (;;) {
    try {
      if (!link_) connect();
      return link_->exchange(obs);
    } catch (const Error&) {
      if (++restarts > max_restarts_) throw;
      link_.reset();
    }
  }
}

}  // namespace sarrt_hil
