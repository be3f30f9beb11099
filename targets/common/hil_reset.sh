#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# hil_reset.sh OUT SAR_HIL SCENARIO QEMU_CMD ELF NM POINTS
# The Cortex-M7 node's flash journal across resets: sar-hil runs a short
# scenario against the firmware under QEMU (QEMU_CMD ... -kernel ELF, with a
# monitor socket) while qemu_resets.py resets the guest (monitor
# system_reset) when the journal holds POINTS slots (plus a random delay;
# a repeated point resets again during the replay). Passes when the mission
# completes, its decisions (columns 1-7 of decisions_*.csv) equal the
# uninterrupted in-process run's, every planned reset landed, after at
# least 3 of them the node replayed observations from its journal, and the
# counts the node reported to the harness after resets are the journal's.
set -eu
out=$1 hil=$2 scenario=$3 qemu=$4 elf=$5 nm=$6 points=$7
args=${HIL_ARGS:-"--strategies mctsjump --plan-iters 300 --update-iters 3 --max-decisions 12 --maps-after 0"}
here=$(dirname "$0")
rm -rf "$out"
mkdir -p "$out"
addr=$("$nm" "$elf" | awk '$3 == "__journal_start" {print $1}')
[ -n "$addr" ] || { echo "no __journal_start in $elf"; exit 1; }
# shellcheck disable=SC2086
"$hil" --scenario "$scenario" $args --out "$out/ref" > "$out/ref.txt" 2>&1 || { cat "$out/ref.txt"; exit 1; }
sock="$out/monitor.sock"
t0=$(date +%s)
# shellcheck disable=SC2086
"$hil" --scenario "$scenario" $args --node-cmd "$qemu -monitor unix:$sock,server=on,wait=off -kernel $elf" \
  --out "$out/resets" > "$out/resets.txt" 2>&1 &
hil_pid=$!
python3 "$here/qemu_resets.py" "$sock" "$addr" "$points" 11 > "$out/driver.txt" 2>&1 || true
rc=0
wait "$hil_pid" || rc=$?
cat "$out/driver.txt"
grep -E 'journal (holds|formatted)|link: node' "$out/resets.txt" | sed 's/^/    /'
echo "    wall $(($(date +%s) - t0)) s"
[ "$rc" -eq 0 ] || { echo "sar-hil failed (rc $rc)"; tail -n 20 "$out/resets.txt"; exit 1; }
planned=$(echo "$points" | tr ',' '\n' | wc -l)
landed=$(grep -c '^qemu_resets: reset' "$out/driver.txt" || true)
[ "$landed" -eq "$planned" ] || { echo "FAIL: $landed of $planned resets landed"; exit 1; }
replays=$(grep -c 'journal holds 1 session, [1-9][0-9]* observations' "$out/resets.txt" || true)
[ "$replays" -ge 3 ] || { echo "FAIL: only $replays boots replayed observations"; exit 1; }
# The node told the harness what it holds after each reset (heartbeat
# custom_mode once active again): each count is one the journal held at a boot.
held=$(sed -n 's/.*node resets seen (holding \([0-9 ]*\) after them).*/\1/p' "$out/resets.txt")
[ -n "$held" ] || { echo "FAIL: the harness heard no observation count after a reset"; exit 1; }
# The first active heartbeat may follow the first observation the harness
# resent after the reset (a 1 Hz heartbeat; on a quiet host the node applies
# it first), so a count is the one of a boot or one more.
for k in $held; do
  grep -q "journal holds 1 session, $k observations" "$out/resets.txt" ||
    grep -q "journal holds 1 session, $((k - 1)) observations" "$out/resets.txt" ||
    { echo "FAIL: node reported $k held, no boot journal had it or one less"; exit 1; }
done
for f in "$out/ref"/decisions_*.csv; do
  g="$out/resets/$(basename "$f")"
  if ! cmp -s "$(cut -d, -f1-7 "$f" > "$f.cmp"; echo "$f.cmp")" "$(cut -d, -f1-7 "$g" > "$g.cmp"; echo "$g.cmp")"; then
    echo "DIFFER: $g vs $f"
    diff "$f.cmp" "$g.cmp" | head -20
    exit 1
  fi
  echo "    identical to the uninterrupted run: $(basename "$f" .csv) ($(($(wc -l < "$f") - 1)) decisions), $landed resets, $replays replays"
done
