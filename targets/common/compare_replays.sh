#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Runs the same mission replay on x86-64 (native), aarch64 (qemu-aarch64) and
# Cortex-M7 (qemu-system-arm, semihosting) and compares the decision logs bit
# for bit (every double is logged as its bit pattern).
# Usage: compare_replays.sh OUTDIR PACK ci|full HOST_REPLAY A64_REPLAY M7_ELF "QEMU_SYSTEM_ARM_CMD"
set -euo pipefail
out=$1 pack=$2 mode=$3 host=$4 a64=$5 m7=$6 qemu=$7
case "$mode" in
  ci) args=() ;;                       # the CI budgets (replay.hpp kCi*)
  full) args=(1000 20 2000) ;;         # every observation, kFull* budgets
  *) echo "unknown mode $mode" >&2; exit 2 ;;
esac
mkdir -p "$out"
"$host" "$pack" "${args[@]}" > "$out/x86_64.log"
qemu-aarch64 "$a64" "$pack" "${args[@]}" > "$out/aarch64.log"
# shellcheck disable=SC2086
$qemu "$m7" 2> "$out/cortex-m7.raw" > "$out/cortex-m7.stdout" || { echo "cortex-m7 replay failed"; cat "$out/cortex-m7.raw"; exit 1; }
grep -v '^icount ' "$out/cortex-m7.raw" > "$out/cortex-m7.log" || true
grep '^icount ' "$out/cortex-m7.raw" > "$out/cortex-m7.icount" || true
status=0
for t in aarch64 cortex-m7; do
  if ! cmp -s "$out/x86_64.log" "$out/$t.log"; then
    echo "replay log of $t differs from x86-64:"; diff "$out/x86_64.log" "$out/$t.log" | head -20; status=1
  fi
done
steps=$(grep -c '^step ' "$out/x86_64.log" || true)
tail -1 "$out/x86_64.log"
if ((status == 0)) && ((steps > 0)); then
  echo "replay ($mode): $steps steps, x86-64 = aarch64 = cortex-m7 bit for bit"
  echo "1 passed, 0 failed"
else
  echo "0 passed, 1 failed"; exit 1
fi
