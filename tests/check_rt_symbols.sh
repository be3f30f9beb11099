#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Link-level proof of the runtime's rules: every symbol libsarrt.a needs from
# outside itself must be on this allow-list. No malloc/free/operator new, no
# exception machinery (__cxa_*), no RTTI, no stdio, and no libm function whose
# results differ between glibc and newlib (sin, cos, atan2, log1p, ...: see
# docs/targets.md); exp, log and sqrt agree bit for bit.
# Usage: check_rt_symbols.sh path/to/libsarrt.a [nm]
set -euo pipefail
lib=$1; nm=${2:-nm}
allowed='^(exp|log|sqrt|floor|ceil|fabs|memcpy|memmove|memset|memcmp)$'
undef=$("$nm" -u "$lib" | awk 'NF == 2 {print $2}' | sort -u)
bad=$(grep -v '^_ZN5sarrt' <<<"$undef" | grep -Ev "$allowed" || true)
if [[ -n "$bad" ]]; then
  echo "libsarrt.a references symbols outside the allow-list:"; echo "$bad"
  echo "1 passed, 1 failed"; exit 1
fi
# Sanity: the check must see the library's own undefined symbols at all.
grep -q '^_ZN5sarrt' <<<"$undef" || { echo "nm saw no symbols in $lib"; exit 1; }
echo "rt symbol allow-list: ok"
