// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Host transports (see transport.hpp).
#include "transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <algorithm>
#include <vector>

#include "sarrt_host/mission.hpp"

namespace sarrt_hil {

using sarrt_host::Error;

namespace {

std::uint64_t mono_ms() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}

/// read/write on file descriptors (stdio, TCP, serial, pty), optionally
/// paced to a baud rate.
class FdHostStream final : public HostStream {
 public:
  FdHostStream(int rfd, int wfd, bool own, std::uint32_t pace_baud = 0)
      : rfd_(rfd), wfd_(wfd), own_(own), baud_(pace_baud) {}
  ~FdHostStream() override {
    if (own_) {
      ::close(rfd_);
      if (wfd_ != rfd_) ::close(wfd_);
    }
  }
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override {
    pollfd p{rfd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout_ms));
    if (r < 0) return errno == EINTR ? 0 : fail("poll", errno);
    if (r == 0) return 0;
    const ssize_t n = ::read(rfd_, dst, static_cast<size_t>(max));
    if (n < 0) return errno == EINTR || errno == EAGAIN ? 0 : fail("read", errno);
    if (n == 0) {
      reason_ = "end of stream (the peer closed it)";
      return -1;
    }
    return static_cast<std::int32_t>(n);
  }
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override {
    std::int32_t done = 0;
    while (done < n) {
      const ssize_t k = ::write(wfd_, src + done, static_cast<size_t>(n - done));
      if (k < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN) {
          pollfd p{wfd_, POLLOUT, 0};
          ::poll(&p, 1, 100);
          continue;
        }
        return fail("write", errno);
      }
      done += static_cast<std::int32_t>(k);
    }
    if (baud_ > 0) {  // emulated line: 10 bits per byte (8N1)
      using clk = std::chrono::steady_clock;
      // The line is busy until next_ (never earlier: idle time is lost);
      // the writer blocks while more than a UART kernel buffer (4096 bytes)
      // is queued, so a late wake-up of this thread costs no line time.
      const auto now = clk::now();
      if (next_ < now) next_ = now;
      next_ += std::chrono::nanoseconds(static_cast<std::int64_t>(n) * 10'000'000'000LL / baud_);
      const auto buffered = std::chrono::nanoseconds(4096LL * 10'000'000'000LL / baud_);
      if (next_ - now > buffered) std::this_thread::sleep_until(next_ - buffered);
    }
    return n;
  }
  std::uint64_t now_ms() noexcept override { return mono_ms(); }

 private:
  std::int32_t fail(const char* what, int e) noexcept {
    reason_ = std::string(what) + ": " + std::strerror(e);
    return -1;
  }
  int rfd_, wfd_;
  bool own_;
  std::uint32_t baud_;
  std::chrono::steady_clock::time_point next_{};
};

/// UDP: one datagram per frame. Listen: replies go to the last sender.
class UdpStream final : public HostStream {
 public:
  UdpStream(int fd, const sockaddr_storage* peer, socklen_t peer_len) : fd_(fd) {
    if (peer != nullptr) {
      peer_ = *peer;
      peer_len_ = peer_len;
    }
  }
  ~UdpStream() override { ::close(fd_); }
  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t timeout_ms) noexcept override {
    if (pos_ < buf_.size()) return serve(dst, max);
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout_ms));
    if (r <= 0) return r < 0 && errno != EINTR ? fail("poll", errno) : 0;
    buf_.resize(65536);
    sockaddr_storage from{};
    socklen_t fl = sizeof(from);
    const ssize_t n = ::recvfrom(fd_, buf_.data(), buf_.size(), 0, reinterpret_cast<sockaddr*>(&from), &fl);
    if (n < 0) {
      buf_.clear();
      // ECONNREFUSED: nobody listens yet at the peer (connect mode): not fatal.
      return errno == EINTR || errno == EAGAIN || errno == ECONNREFUSED ? 0 : fail("recvfrom", errno);
    }
    buf_.resize(static_cast<size_t>(n));
    pos_ = 0;
    peer_ = from;
    peer_len_ = fl;
    return serve(dst, max);
  }
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override {
    if (peer_len_ == 0) return n;  // nobody to talk to yet (listen mode): dropped, like a radio
    const ssize_t k = ::sendto(fd_, src, static_cast<size_t>(n), 0, reinterpret_cast<const sockaddr*>(&peer_), peer_len_);
    if (k < 0 && errno != ECONNREFUSED && errno != EAGAIN && errno != ENOBUFS) return fail("sendto", errno);
    return n;
  }
  std::uint64_t now_ms() noexcept override { return mono_ms(); }

 private:
  std::int32_t serve(std::uint8_t* dst, std::int32_t max) noexcept {
    const size_t k = std::min(buf_.size() - pos_, static_cast<size_t>(max));
    std::memcpy(dst, buf_.data() + pos_, k);
    pos_ += k;
    return static_cast<std::int32_t>(k);
  }
  std::int32_t fail(const char* what, int e) noexcept {
    reason_ = std::string(what) + ": " + std::strerror(e);
    return -1;
  }
  int fd_;
  sockaddr_storage peer_{};
  socklen_t peer_len_ = 0;
  std::vector<std::uint8_t> buf_;
  size_t pos_ = 0;
};

void split_host_port(const std::string& spec, const std::string& rest, std::string* host, std::string* port) {
  const size_t c = rest.rfind(':');
  if (c == std::string::npos || c == 0 || c + 1 >= rest.size())
    throw Error("link '" + spec + "': expected HOST:PORT");
  *host = rest.substr(0, c);
  *port = rest.substr(c + 1);
}

addrinfo* resolve(const std::string& spec, const std::string& host, const std::string& port, int socktype,
                  bool passive) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = socktype;
  if (passive) hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  const int e = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &res);
  if (e != 0 || res == nullptr) throw Error("link '" + spec + "': " + ::gai_strerror(e));
  return res;
}

speed_t baud_const(const std::string& spec, std::uint32_t b) {
  switch (b) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: throw Error("link '" + spec + "': unsupported baud rate " + std::to_string(b));
  }
}

}  // namespace

std::unique_ptr<HostStream> open_transport(const std::string& spec) {
  if (spec == "stdio" || spec.empty()) return std::make_unique<FdHostStream>(0, 1, false);
  const size_t c = spec.find(':');
  if (c == std::string::npos) throw Error("link '" + spec + "': unknown transport (stdio, udp, udpin, tcp, tcpin, serial, pty)");
  const std::string kind = spec.substr(0, c), rest = spec.substr(c + 1);
  if (kind == "udp" || kind == "udpin") {
    std::string host, port;
    split_host_port(spec, rest, &host, &port);
    addrinfo* ai = resolve(spec, host, port, SOCK_DGRAM, kind == "udpin");
    const int fd = ::socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
    if (fd < 0) {
      ::freeaddrinfo(ai);
      throw Error("link '" + spec + "': socket: " + std::strerror(errno));
    }
    int big = 4 << 20;
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &big, sizeof big);
    std::unique_ptr<HostStream> s;
    if (kind == "udpin") {
      int one = 1;
      ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (::bind(fd, ai->ai_addr, ai->ai_addrlen) != 0) {
        const int e = errno;
        ::freeaddrinfo(ai);
        ::close(fd);
        throw Error("link '" + spec + "': bind: " + std::strerror(e));
      }
      s = std::make_unique<UdpStream>(fd, nullptr, 0);
    } else {
      sockaddr_storage peer{};
      std::memcpy(&peer, ai->ai_addr, ai->ai_addrlen);
      s = std::make_unique<UdpStream>(fd, &peer, ai->ai_addrlen);
    }
    ::freeaddrinfo(ai);
    return s;
  }
  if (kind == "tcp" || kind == "tcpin") {
    std::string host, port;
    split_host_port(spec, rest, &host, &port);
    addrinfo* ai = resolve(spec, host, port, SOCK_STREAM, kind == "tcpin");
    int fd = ::socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
    if (fd < 0) {
      ::freeaddrinfo(ai);
      throw Error("link '" + spec + "': socket: " + std::strerror(errno));
    }
    if (kind == "tcpin") {
      int one = 1;
      ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (::bind(fd, ai->ai_addr, ai->ai_addrlen) != 0 || ::listen(fd, 1) != 0) {
        const int e = errno;
        ::freeaddrinfo(ai);
        ::close(fd);
        throw Error("link '" + spec + "': bind/listen: " + std::strerror(e));
      }
      const int cfd = ::accept(fd, nullptr, nullptr);
      ::close(fd);
      fd = cfd;
    } else {
      // Retry for up to 5 s: the listener may still be starting.
      int r = -1;
      for (int k = 0; k < 100; ++k) {
        r = ::connect(fd, ai->ai_addr, ai->ai_addrlen);
        if (r == 0 || errno != ECONNREFUSED) break;
        ::close(fd);
        fd = ::socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (r != 0) {
        const int e = errno;
        ::freeaddrinfo(ai);
        ::close(fd);
        throw Error("link '" + spec + "': connect: " + std::strerror(e));
      }
    }
    ::freeaddrinfo(ai);
    if (fd < 0) throw Error("link '" + spec + "': accept: " + std::strerror(errno));
    int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return std::make_unique<FdHostStream>(fd, fd, true);
  }
  if (kind == "ptymaster") {
    const size_t k = rest.rfind(':');
    if (k == std::string::npos || k == 0) throw Error("link '" + spec + "': expected LINK:BAUD");
    const std::string link = rest.substr(0, k);
    const std::uint32_t baud = static_cast<std::uint32_t>(std::stoul(rest.substr(k + 1)));
    int m = -1, sl = -1;
    if (::openpty(&m, &sl, nullptr, nullptr, nullptr) != 0) throw Error("link '" + spec + "': openpty: " + std::strerror(errno));
    termios t{};
    ::tcgetattr(sl, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(sl, TCSANOW, &t);  // raw before the other end opens it (no echo, no CR/LF mapping)
    char name[256] = {};
    ::ttyname_r(sl, name, sizeof name);
    ::unlink(link.c_str());
    if (::symlink(name, link.c_str()) != 0) {
      ::close(m), ::close(sl);
      throw Error("link '" + spec + "': symlink " + link + ": " + std::strerror(errno));
    }
    // The slave stays open here too, so the master never sees a hang-up
    // while the other end (re)opens it.
    (void)sl;
    return std::make_unique<FdHostStream>(m, m, true, baud);
  }
  if (kind == "serial" || kind == "pty") {
    const size_t k = rest.rfind(':');
    if (k == std::string::npos || k == 0) throw Error("link '" + spec + "': expected PATH:BAUD");
    const std::string path = rest.substr(0, k);
    std::uint32_t baud = 0;
    try {
      size_t used = 0;
      const unsigned long b = std::stoul(rest.substr(k + 1), &used);
      if (used != rest.size() - k - 1 || b == 0 || b > 4000000) throw 0;
      baud = static_cast<std::uint32_t>(b);
    } catch (...) {
      throw Error("link '" + spec + "': bad baud rate '" + rest.substr(k + 1) + "'");
    }
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY);
    if (fd < 0) throw Error("link '" + spec + "': open " + path + ": " + std::strerror(errno));
    termios t{};
    if (::tcgetattr(fd, &t) == 0) {
      ::cfmakeraw(&t);
      t.c_cflag |= CLOCAL | CREAD;
      t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
      const speed_t sp = baud_const(spec, baud);
      ::cfsetispeed(&t, sp);
      ::cfsetospeed(&t, sp);
      t.c_cc[VMIN] = 0;
      t.c_cc[VTIME] = 0;
      if (::tcsetattr(fd, TCSANOW, &t) != 0) {
        const int e = errno;
        ::close(fd);
        throw Error("link '" + spec + "': tcsetattr: " + std::strerror(e));
      }
    } else if (kind == "serial") {
      const int e = errno;
      ::close(fd);
      throw Error("link '" + spec + "': not a tty: " + std::strerror(e));
    }
    return std::make_unique<FdHostStream>(fd, fd, true, kind == "pty" ? baud : 0);
  }
  throw Error("link '" + spec + "': unknown transport '" + kind + "' (stdio, udp, udpin, tcp, tcpin, serial, pty)");
}

std::unique_ptr<HostStream> fd_transport(int rfd, int wfd, bool own, std::uint32_t pace_baud) {
  return std::make_unique<FdHostStream>(rfd, wfd, own, pace_baud);
}

std::vector<std::string> shell_split(const std::string& cmd) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (size_t i = 0; i < cmd.size(); ++i) {
    const char c = cmd[i];
    if (c == '\'') {
      const size_t e = cmd.find('\'', i + 1);
      if (e == std::string::npos) throw Error("--node-cmd: unterminated single quote");
      w += cmd.substr(i + 1, e - i - 1);
      i = e;
      in_word = true;
    } else if (c == '"') {
      size_t j = i + 1;
      for (; j < cmd.size() && cmd[j] != '"'; ++j) {
        if (cmd[j] == '\\' && j + 1 < cmd.size() &&
            (cmd[j + 1] == '"' || cmd[j + 1] == '\\' || cmd[j + 1] == '$' || cmd[j + 1] == '`'))
          ++j;
        w += cmd[j];
      }
      if (j >= cmd.size()) throw Error("--node-cmd: unterminated double quote");
      i = j;
      in_word = true;
    } else if (c == '\\') {
      if (i + 1 < cmd.size()) w += cmd[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(w), w.clear(), in_word = false;
    } else {
      w += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(w);
  return words;
}

}  // namespace sarrt_hil
