// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// icount.hpp: instruction counts of named code regions under callgrind.
//
// Run a bench as  valgrind --tool=callgrind --collect-atstart=no
// --callgrind-out-file=DIR/cg.%p <bench> ...  (tools/icount does this): each
// Region collects only while it lives and then dumps its count as a
// separate profile part named "<name> calls=<k>"; tools/icount sums the
// parts by name and prints instructions per call. Outside valgrind the
// client requests are a few no-op instructions.
#pragma once
#include <valgrind/callgrind.h>

#include <string>

namespace bench_icount {

/// True when the process runs under valgrind (then time is meaningless).
inline bool under_valgrind() { return RUNNING_ON_VALGRIND != 0; }

/// Collects instructions from construction to destruction; `calls` is how
/// many calls of the measured routine the region holds.
class Region {
 public:
  Region(std::string name, long calls) : name_(std::move(name) + " calls=" + std::to_string(calls)) {
    CALLGRIND_TOGGLE_COLLECT;
  }
  ~Region() {
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT(name_.c_str());
  }
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;

 private:
  std::string name_;
};

}  // namespace bench_icount
