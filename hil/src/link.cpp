// Harness side of the link (see link.hpp).
#include "link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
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

std::int32_t FdStream::read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept {
  pollfd p{rfd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout_ms));
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (r == 0) return 0;
  const ssize_t n = ::read(rfd_, dst, static_cast<size_t>(max));
  if (n < 0) return errno == EINTR || errno == EAGAIN ? 0 : -1;
  if (n == 0) return -1;  // EOF
  return static_cast<std::int32_t>(n);
}

std::int32_t FdStream::write(const std::uint8_t* src, std::int32_t n) noexcept {
  std::int32_t done = 0;
  while (done < n) {
    const ssize_t k = ::write(wfd_, src + done, static_cast<size_t>(n - done));
    if (k < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    done += static_cast<std::int32_t>(k);
  }
  return n;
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
  stream_ = std::make_unique<FdStream>(from_child_, to_child_);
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

std::vector<std::string> split_command(const std::string& cmd) {
  std::vector<std::string> words;
  std::string w;
  for (char c : cmd) {
    if (c == ' ' || c == '\t') {
      if (!w.empty()) words.push_back(w), w.clear();
    } else {
      w += c;
    }
  }
  if (!w.empty()) words.push_back(w);
  return words;
}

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

LinkBrain::LinkBrain(ByteStream& io, const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg,
                     std::uint32_t retry_ms, std::uint32_t give_up_ms)
    : io_(io), retry_ms_(retry_ms), give_up_ms_(give_up_ms), scratch_(std::make_unique<sarrt::PackScratch>()) {
  if (sarrt::validate_pack(pack.data(), pack.size, *scratch_, &view_) != sarrt::Status::kOk)
    throw Error("link: invalid pack");
  mission_ = view_.mission;
  std::uint8_t p[kMaxPayload] = {};
  const std::uint32_t crc = sarrt::crc32(pack.data(), pack.size);
  pack_sar_pack_begin(SarPackBegin{cfg.seed, static_cast<std::uint32_t>(pack.size), crc,
                                   static_cast<std::uint32_t>(cfg.plan_iters),
                                   static_cast<std::uint32_t>(cfg.update_iters),
                                   static_cast<std::uint8_t>(cfg.strategy)},
                      p);
  std::vector<std::uint8_t> begin(p, p + kMaxPayload);
  // Stop-and-wait: BEGIN until an ack, then the chunk at the acked offset.
  const std::uint8_t* bytes = reinterpret_cast<const std::uint8_t*>(pack.data());
  std::uint32_t acked = 0xFFFFFFFFu;
  std::uint64_t last_progress = steady_ms();
  bool need_begin = true;
  for (;;) {
    if (need_begin) {
      send(kMsgSarPackBegin, begin.data());
    } else {
      SarPackChunk c{};
      c.offset = acked;
      const std::uint32_t left = static_cast<std::uint32_t>(pack.size) - acked;
      c.len = static_cast<std::uint8_t>(left < static_cast<std::uint32_t>(kChunkData) ? left : kChunkData);
      std::memcpy(c.data, bytes + acked, c.len);
      std::uint8_t q[kMaxPayload] = {};
      pack_sar_pack_chunk(c, q);
      send(kMsgSarPackChunk, q);
    }
    Frame f;
    const std::uint64_t t0 = steady_ms();
    bool got = false;
    while (steady_ms() - t0 < retry_ms_) {
      if (!wait_frame(&f, retry_ms_)) continue;
      if (f.msgid != kMsgSarPackAck) continue;
      const SarPackAck a = unpack_sar_pack_ack(f.payload);
      if (a.crc32 != crc) continue;  // ack of an older session
      if (a.state == 2)
        throw Error(std::string("node refused the pack: ") + sarrt::status_name(static_cast<sarrt::Status>(a.init_status)));
      if (a.state == 1) return;
      need_begin = false;
      if (a.received != acked) last_progress = steady_ms();
      acked = a.received;
      got = true;
      break;
    }
    if (!got) ++stats.retransmissions;
    if (steady_ms() - last_progress > give_up_ms_) throw Error("link: pack transfer timed out");
  }
}

void LinkBrain::send(std::uint32_t msgid, const std::uint8_t* payload) {
  std::uint8_t frame[kMaxFrame];
  const std::int32_t n = encode_frame(msgid, seq_++, 255, 190, payload, frame);  // GCS-like sysid 255, MAV_COMP_ID_MISSIONPLANNER
  ++stats.frames_out;
  if (io_.write(frame, n) < 0) throw Error("link: node closed the stream");
}

bool LinkBrain::wait_frame(Frame* f, std::uint32_t timeout_ms) {
  for (;;) {
    if (!pending_.empty()) {
      const std::int32_t k = dec_.push(pending_.data(), static_cast<std::int32_t>(pending_.size()));
      pending_.erase(pending_.begin(), pending_.begin() + k);
    }
    if (dec_.poll(f)) {
      ++stats.frames_in;
      return true;
    }
    if (!pending_.empty()) continue;
    std::uint8_t buf[512];
    const std::int32_t n = io_.read(buf, sizeof(buf), timeout_ms);
    if (n < 0) throw Error("link: node closed the stream");
    if (n == 0) return false;
    pending_.insert(pending_.end(), buf, buf + n);
  }
}

SarDecision LinkBrain::exchange(const SarObservation& obs) {
  std::uint8_t p[kMaxPayload] = {};
  pack_sar_observation(obs, p);
  std::uint8_t pos[kMaxPayload] = {};
  LocalPositionNed lp{};
  lp.time_boot_ms = static_cast<std::uint32_t>(obs.time_min * 60000.0f);
  cell_to_ned(*mission_, obs.cell, &lp.x, &lp.y);
  lp.z = -50.0f;
  pack_local_position_ned(lp, pos);
  const std::uint64_t start = steady_ms();
  for (;;) {
    send(kMsgLocalPositionNed, pos);
    send(kMsgSarObservation, p);
    const std::uint64_t t0 = steady_ms();
    Frame f;
    // The node may take a while (update + plan): the retry timer runs from
    // the last frame heard, so a busy node is not flooded.
    std::uint64_t heard = t0;
    while (steady_ms() - heard < retry_ms_) {
      if (!wait_frame(&f, retry_ms_)) continue;
      heard = steady_ms();
      if (f.msgid != kMsgSarDecision) continue;
      const SarDecision d = unpack_sar_decision(f.payload);
      if (d.obs_id != obs.obs_id) {
        ++stats.stale;  // a late duplicate of an older decision
        continue;
      }
      return d;
    }
    ++stats.retransmissions;
    if (steady_ms() - start > give_up_ms_) throw Error("link: no decision for observation " + std::to_string(obs.obs_id));
  }
}

}  // namespace sarrt_hil
