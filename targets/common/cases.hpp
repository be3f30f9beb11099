// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// cases.hpp: the computations of the Cortex-M7 on-target tests, shared with
// the host tool that generates their references (targets/host/mkref.cpp), so
// both run exactly the same code. Device rules: no heap, noexcept.
#pragma once
#include <cstdint>

#include "replay.hpp"
#include "sarrt/rt.hpp"

namespace sarrt_targets {

/// Fills V (n + nnz_l doubles, zeroed here) of part `part` with the prior
/// precision at the part's initial theta (Q(theta_init) on the field block,
/// 1/sd^2 on the fixed effects, docs/model.md 3), factors it in place (LDL') and
/// returns log det in *logdet. work.x must be zero ([n]), work.iw [3n].
/// O(flops of one factorization). Fails with the factorization's status.
[[nodiscard]] sarrt::Status factor_case(const sarrt::LaplaceModel& m, double* V, const sarrt::LdlWork& work,
                                        double* logdet) noexcept;
/// The same with the n + nnz_l slots in the segments of `vals` (ldl.hpp
/// LdlValues; bit-identical results for every split).
[[nodiscard]] sarrt::Status factor_case(const sarrt::LaplaceModel& m, const sarrt::LdlValues& vals,
                                        const sarrt::LdlWork& work, double* logdet) noexcept;

/// One step of a mission: init from the pack, observe obs, update with
/// `update_iterations`, plan with `plan_iterations`. *post_hash gets the
/// FNV-1a 64 of theta, eta_mean, eta_var of every part; *plan the plan.
[[nodiscard]] sarrt::Status one_step(sarrt::Workspace& ws, const void* pack, std::size_t len, const ReplayObs& obs,
                                     std::int64_t update_iterations, std::int64_t plan_iterations,
                                     std::uint64_t* post_hash, sarrt::Plan* plan) noexcept;
/// The same with the runtime's memory in caller-provided regions.
[[nodiscard]] sarrt::Status one_step(const sarrt::Memory& mem, const void* pack, std::size_t len, const ReplayObs& obs,
                                     std::int64_t update_iterations, std::int64_t plan_iterations,
                                     std::uint64_t* post_hash, sarrt::Plan* plan) noexcept;

}  // namespace sarrt_targets
