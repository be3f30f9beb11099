#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# tests/check_rt_symbols.sh for a cross-built libsarrt.a with the cross nm.
# The compiler's own runtime helpers (ARM EABI __aeabi_* integer division and
# conversions from libgcc) are not library calls in the sense of the rule
# (no heap, no exceptions, no divergent libm) and are dropped from the list.
# Usage: check_cross_symbols.sh path/to/check_rt_symbols.sh libsarrt.a NM
set -euo pipefail
check=$1 lib=$2 nm=$3
wrap=$(mktemp)
trap 'rm -f "$wrap"' EXIT
cat > "$wrap" <<EOS
#!/usr/bin/env bash
"$nm" "\$@" | grep -Ev ' (__aeabi_[a-z0-9]+)$'
EOS
chmod +x "$wrap"
echo "helpers dropped: $("$nm" -u "$lib" | awk 'NF == 2 {print $2}' | grep -E '^__aeabi_' | sort -u | tr '\n' ' ')"
"$check" "$lib" "$wrap"
