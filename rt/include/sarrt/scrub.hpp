// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/scrub.hpp: re-checking the pack after init (a pack sits in flash or
// RAM for hours; bit flips and stray writes elsewhere in the firmware can
// change it after validate_pack accepted it).
//
// Two mechanisms, both armed by init() and kept in the Workspace:
//
//  1. Scrubbing, verify_pack(ws, max_bytes): the pack's CRC-32 recomputed
//     incrementally, at most max_bytes per call, so that a flight controller
//     can scrub it in idle time (between decisions). A pass covers the whole
//     pack: bytes [24, total) against the CRC validated at init, and the
//     header bytes [0, 24) against their value at init. When a pass ends with
//     a mismatch the workspace is marked corrupt.
//
//  2. A guard at every update() and plan(), BEFORE any kernel reads the
//     pack and again at the END of the call, before its result is kept: a
//     64-bit Fletcher sum (two additions per 8-byte word) compared
//     with its value at init, over the whole pack for update(), over what
//     the planner reads (the mission struct and the explore times) for
//     plan(). A mismatch marks the workspace corrupt. Any change of a single
//     8-byte word is detected with certainty (it changes the first sum by a
//     non-zero amount modulo 2^64); the scrub's CRC catches the multi-word
//     patterns a sum could miss.
//
// Once the workspace is marked corrupt (by either), observe(), move_to(),
// update() and plan() refuse with kCorruptPack and change nothing: the last
// good belief (belief(), the posteriors; but see "DURING" below), the last plan's diagnostics and the
// planner's previous best plan stay readable. Only a successful init()
// (of a good pack) clears the mark.
//
// Why a guard rather than bounds-safe kernels. The kernels (gmrf, ldl,
// laplace, planner) index arrays with pack indices (Q2L/B2L/F2L slots, Lp,
// Li, perm, Qp, Qi) in their inner loops, and read pack values (covariates,
// explore times, Q entries, priors) that validate_pack bounded. Bounds-safe
// indexing adds a compare and branch to every indexed access of every
// factorization, does not stop a changed value (a NaN explore time, a
// covariate of 1e308) from putting NaN into the belief, and spreads the
// check over every kernel. Measured in instructions (callgrind, one run per
// pack; command `tools/scrub_cost`, which prints these figures):
//  - the guard, both checks of a call (at its start and at its end): demo
//    pack (107,160 bytes) 134 k per update = 0.51 % of an incremental
//    update (26.0 M), 2.9 k per plan = 0.10 % of a 1,000-iteration
//    MCTSJump plan; the paper's 50 x 33 pack (778,608 bytes) 0.97 M =
//    0.34 % of an update (284 M), 16.6 k = 0.23 % of a plan;
//  - bounds-safe index use (bench_bounds: one simplicial left-looking LDL'
//    of the pack's part-0 pattern, the algorithm of ldl_factor_reference,
//    compiled from one template with and without a check of every index
//    before its use, same input): +14.1 % per factorization on the demo
//    pack (1.39 M -> 1.59 M), +11.9 % on the 50 x 33 pack (24.7 M ->
//    27.7 M). At that share of the production ldl_factor (15.1 M) and
//    the ~7 factorizations of an update, the checks would cost ~13 M = ~4.4 %
//    of an update for the factorization alone (selected inverse, assembly
//    and the Laplace loops not counted): about 13 times both guards, and
//    covering indices only;
//  - a full CRC of the pack at every call instead (13.6 instructions per
//    byte): 3.7-5.6 % of an update and 51-147 % of a plan.
// Hence the guard sum per call and the CRC in idle time.
//
// A change DURING an update or plan call (after the guard at its start) is
// seen by the guard at its end: the call returns kCorruptPack and marks the
// workspace, belief() is not refreshed from what the call computed and the
// last plan's diagnostics stay (test Scrub.ChangeDuringUpdateOrPlanIsRefusedAtTheEnd). Not undone: the
// posteriors (eta_mean, eta_var, theta) that update() committed in place
// during such a call (a copy to restore them would cost the memory of the
// posteriors again); every later call refuses, so they feed nothing. Not
// covered: a kernel reading a changed index during the call itself (the
// window is that call's duration).
#pragma once
#include <cstddef>
#include <cstdint>

#include "sarrt/status.hpp"

namespace sarrt {

struct Workspace;

/// Why a workspace was marked corrupt.
enum class ScrubFinding : std::uint32_t {
  kNone = 0,
  kCrcMismatch = 1,    ///< a full scrub pass found a CRC (or header) mismatch
  kGuardMismatch = 2,  ///< update() or plan() found the pack's guard sum changed
};

/// What one verify_pack call did.
struct ScrubReport {
  std::uint32_t bytes_checked;  ///< bytes of the CRC pass read by this call (<= max_bytes)
  std::uint32_t position;       ///< where the running pass stands, in [24, total]
  std::uint32_t passes;         ///< clean passes completed since init
  bool pass_completed;          ///< this call ended a pass (clean or not)
  ScrubFinding finding;         ///< kNone while the pack is as validated
};

/// Advances the scrub pass by at most max_bytes bytes (O(max_bytes), about
/// 10 instructions per byte; max_bytes == 0 only reports). At the end of a
/// pass compares with the CRC validated at init and starts the next pass.
/// Returns kOk while every completed pass matched; kCorruptPack once one did
/// not (then, and on every later call, observe/move_to/update/plan refuse
/// with kCorruptPack; see the top of this file); kNotInitialized before a
/// successful init(). report may be null.
[[nodiscard]] Status verify_pack(Workspace& ws, std::size_t max_bytes, ScrubReport* report) noexcept;

/// Continues the Fletcher-64 guard sums `out` (start from {0, 0}) over len
/// bytes (8-byte aligned; a tail shorter than 8 bytes is zero-padded).
/// O(len), two additions per 8-byte word. Cannot fail.
void pack_guard_sum(const void* data, std::size_t len, std::uint64_t out[2]) noexcept;

}  // namespace sarrt
