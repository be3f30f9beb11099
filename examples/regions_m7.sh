#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# examples/regions_m7.sh PACK [DECISIONS]: examples/regions.c with the
# Cortex-M7 capacity profile, built on the host from the rt sources (64-bit:
# the scratch piece is 8 bytes larger than on the 32-bit M7; every other
# piece is the same). Prints the per-piece table for PACK and runs it.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for f in "$src"/rt/src/*.cpp; do
  c++ -std=c++17 -O2 -ffp-contract=off -fno-exceptions -fno-rtti -DSARRT_PROFILE_CORTEX_M7 -I"$src/rt/include" \
    -c "$f" -o "$work/$(basename "$f" .cpp).o"
done
cc -std=c99 -O2 -Wall -Wextra -pedantic -Werror -DSARRT_PROFILE_CORTEX_M7 -I"$src/rt/include" \
  "$src/examples/regions.c" "$work"/*.o -lstdc++ -lm -o "$work/regions_m7"
"$work/regions_m7" "$@"
