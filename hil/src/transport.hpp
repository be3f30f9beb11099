// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/src/transport.hpp: byte streams of the host side of the link (harness
// and sar-node): pipes/stdio, UDP (listen or connect), TCP (listen or
// connect), serial devices (termios, baud rate) and a pty with its baud rate
// emulated (tests, benchmark). Each write() is one MAVLink frame (one UDP
// datagram). Host only.
//
//   stdio                 stdin/stdout (a pipe to the harness)
//   udpin:HOST:PORT       bind and answer the last sender (MAVLink convention:
//                         the node listens, PX4 SITL / QGroundControl send)
//   udp:HOST:PORT         send to HOST:PORT from an ephemeral port
//   tcpin:HOST:PORT       accept one connection
//   tcp:HOST:PORT         connect
//   serial:PATH:BAUD      a serial device, raw 8N1 at BAUD
//   pty:PATH:BAUD         a pty (or any tty) at BAUD emulated: writes are paced
//                         to 10 bits per byte (a pty has no line rate)
//   ptymaster:LINK:BAUD   creates a pty pair, symlinks its slave to LINK (for
//                         the other end's pty:LINK:BAUD) and talks on the master
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "node.hpp"

namespace sarrt_hil {

/// A host byte stream that can say why it closed.
class HostStream : public ByteStream {
 public:
  virtual ~HostStream() = default;
  /// Why read()/write() returned < 0 ("" while open).
  const std::string& closed_reason() const { return reason_; }

 protected:
  std::string reason_;
};

/// Opens a stream from a spec (see above). Throws sarrt_host::Error with
/// the spec and the system error on failure. Loopback addresses only are
/// used by the tests; any address works.
std::unique_ptr<HostStream> open_transport(const std::string& spec);

/// A stream over open descriptors (read, write; closed with the stream if
/// own), writes paced to pace_baud (0: not paced).
std::unique_ptr<HostStream> fd_transport(int rfd, int wfd, bool own, std::uint32_t pace_baud);

/// Splits a command line like a POSIX shell (single and double quotes,
/// backslash escapes; no expansion). Throws on an unterminated quote.
std::vector<std::string> shell_split(const std::string& cmd);

}  // namespace sarrt_hil
