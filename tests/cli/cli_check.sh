#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Command-line conventions and option validation of the host tools
# (docs/cli.md; issue 14 item 10, issue 15). One case per CTest:
#   cli_check.sh CASE BUILD_DIR SOURCE_DIR
# Each case runs a tool and checks its exit code and that its message names
# the option (or file) and the problem.
set -u
CASE=$1; B=$2; S=$3
HIL=$B/hil/sar-hil; EXP=$B/hil/sar-experiment; FIT=$B/tools/sar-fit
PRE=$B/precompute/sar-precompute; MAP=$B/precompute/sar-map
D=$S/hil/scenarios/D.toml; CSV=$S/tests/data/fit/cells_6x5.csv
T=${TMPDIR:-/tmp}/sarrt_cli_check_$$; mkdir -p "$T"; trap 'rm -rf "$T"' EXIT
fails=0
# expect CODE PATTERN cmd...: exit code CODE (or "nonzero") and stdout+stderr matching PATTERN (grep -E)
expect() {
  code=$1; pat=$2; shift 2
  "$@" >"$T/out" 2>&1; rc=$?
  if [ "$code" = nonzero ]; then ok_rc=$([ $rc -ne 0 ] && echo 1 || echo 0); else ok_rc=$([ $rc -eq "$code" ] && echo 1 || echo 0); fi
  if [ "$ok_rc" = 1 ] && grep -Eq -- "$pat" "$T/out"; then
    echo "ok   [$rc] $*"
  else
    echo "FAIL [$rc, wanted $code /$pat/] $*"; sed 's/^/     | /' "$T/out" | head -5; fails=$((fails + 1))
  fi
}
H="$HIL --scenario $D --max-decisions 1 --out $T/h"
case $CASE in
  version)
    V=$(sed -n 's/^project(sarrt VERSION \([0-9.]*\).*/\1/p' "$S/CMakeLists.txt")
    [ -n "$V" ] || { echo "FAIL: no project version in CMakeLists.txt"; fails=1; }
    for tool in "$HIL" "$EXP" "$FIT" "$PRE" "$MAP"; do expect 0 "^sar-[a-z]+ \(sarrt $V\)$" "$tool" --version; done ;;
  help_defaults)
    expect 0 "--stop-fraction FLOAT:in \(0, 1\]=0\.5" "$HIL" --help
    expect 0 "--t-max FLOAT:in \(0, 1000000000\]=1e\+09" "$HIL" --help
    expect 0 "--plan-iters INT:.*=100000" "$EXP" --help
    expect 0 "--t-max FLOAT.*=3000" "$EXP" --help
    expect 0 "--fine-m FLOAT.*=2" "$MAP" --help
    expect 0 "--ordering TEXT.*=best" "$FIT" --help ;;
  plan_iters)
    expect 105 "--plan-iters: '0' is outside \[1, 100000000\]" $H --plan-iters 0
    expect 105 "--plan-iters: '-5' is outside" $H --plan-iters -5
    expect 105 "--plan-iters: '-5' is outside" "$EXP" --plan-iters -5 --out "$T/e" ;;
  stop_fraction)
    expect 105 "--stop-fraction: 'NaN' is not a plain decimal number" $H --stop-fraction NaN
    expect 105 "--stop-fraction: '2' must be > 0 and <= 1" $H --stop-fraction 2
    expect 105 "--stop-fraction: '0' must be > 0" "$EXP" --stop-fraction 0 --out "$T/e" ;;
  t_max)
    expect 105 "--t-max: '-1' must be > 0" $H --t-max -1
    expect 105 "--t-max: 'inf' is not a plain decimal" "$EXP" --t-max inf --out "$T/e" ;;
  not_a_number)
    expect 105 "--plan-iters: 'abc' is not a plain decimal number" $H --plan-iters abc
    expect 105 "--replicate: '0x10' is not a plain decimal number" $H --replicate 0x10
    expect 105 "--jobs: '010' is not a plain decimal number" "$EXP" -j 010 --out "$T/e"
    expect 105 "--hx: '0x50' is not a plain decimal number" "$FIT" "$CSV" --hx 0x50 --hy 70
    expect 105 "--fixed: '1e400' is not a finite number" "$PRE" --compare 5x5 --fixed 1e400 ;;
  scenario_values)
    sed -e 's#"../../data/missions/bayreuth.toml"#"'"$S"'/data/missions/bayreuth.toml"#' \
        -e 's/x_m = 1840.0/x_m = "1840"/' "$D" > "$T/s1.toml"
    expect 1 "s1.toml:14: key 'sites\[0\]\.x_m': expected a number" "$HIL" --scenario "$T/s1.toml" --out "$T/h"
    sed -e 's#"../../data/missions/bayreuth.toml"#"'"$S"'/data/missions/bayreuth.toml"#' \
        -e 's/min = 1500.0, max = 6000.0/min = 1e12, max = 1e12/' "$D" > "$T/s2.toml"
    expect 1 "key 'truth.total_persons': the expected number of persons must be at most 1e\+07" \
        "$HIL" --scenario "$T/s2.toml" --out "$T/h"
    sed -e 's#"../../data/missions/bayreuth.toml"#"'"$S"'/data/missions/bayreuth.toml"#' \
        -e '1i seed = 3' "$D" > "$T/s3.toml"
    expect 1 "s3.toml:1: key 'seed': unknown key" "$HIL" --scenario "$T/s3.toml" --out "$T/h" ;;
  fit_options)
    expect 105 "--max-eb-steps: '-5' is outside \[0, 100000\]" "$FIT" "$CSV" --hx 80 --hy 70 --max-eb-steps -5
    expect 105 "--p-rho: '1' must be > 0 and <= 0.999" "$FIT" "$CSV" --hx 80 --hy 70 --p-rho 1
    sed 's/^0,0,0,NA,NA,NA,0.5,/0,0,0,NA,NA,NA,0x1p-1,/' "$CSV" > "$T/hex.csv"
    expect 1 "hex.csv:3: column 'building': '0x1p-1' is not a number in plain decimal" \
        "$FIT" "$T/hex.csv" --hx 80 --hy 70 --population building -o "$T/f.json" ;;
  fit_binary)
    head -c 300 "$B/tools/sar-fit" > "$T/garbage.csv"
    expect 1 "garbage.csv:1: not a text CSV \(control byte 0x7F at offset 0\)" \
        "$FIT" "$T/garbage.csv" --hx 80 --hy 70 -o "$T/f.json"
    if LC_ALL=C grep -q "$(printf 'ELF\002')" "$T/out"; then echo "FAIL: binary bytes echoed"; fails=$((fails + 1)); fi ;;
  fit_file_name)
    # A covariate outside the pack's limit: the message names the file and line.
    awk -F, 'BEGIN{OFS=","} NR==3{$7="5000"} {print}' "$CSV" > "$T/big.csv"
    expect 1 "big.csv:3: column 'building': 5000" "$FIT" "$T/big.csv" --hx 80 --hy 70 --population building -o "$T/f.json" ;;
  osm_truncated)
    mkdir -p "$T/maps" "$T/missions"
    head -c 60000 "$S/data/maps/kotka_karhula_fi_2019.osm.pbf" > "$T/maps/kotka_karhula_fi_2019.osm.pbf"
    cp "$S/data/missions/kotka.toml" "$T/missions/"
    expect 1 "kotka_karhula_fi_2019.osm.pbf: truncated OSM extract: block 2 at byte 39912 needs 65473 bytes" \
        "$MAP" "$T/missions/kotka.toml" -o "$T/out_map"
    expect 1 "truncated OSM extract" "$PRE" "$T/missions/kotka.toml" -o "$T/k.sarpack" ;;
  node_cannot_start)
    expect 1 "cannot start the node '/nonexistent/sar-node': no such file" $H --link --node /nonexistent/sar-node
    expect 1 "cannot start the node 'no-such-emulator-xyz': not found in PATH" $H --node-cmd "no-such-emulator-xyz -x"
    expect 1 "cannot start the node '$S/README.md' \(--node\): not executable" \
        "$EXP" --link --node "$S/README.md" --scenarios D --replicates 1 --out "$T/e" ;;
  mavlink_ids)
    # The harness's MAVLink identity (hil/README.md, identity): 1..255, the option named.
    NODE=$B/hil/sar-node
    expect 105 "--sysid: '0' is outside \[1, 255\]" $H --sysid 0
    expect 105 "--compid: '256' is outside \[1, 255\]" $H --compid 256
    expect 105 "--sysid: 'x' is not a plain decimal number" $H --sysid x
    expect 105 "--compid: '0' is outside \[1, 255\]" "$EXP" --link --compid 0 --out "$T/e"
    expect 105 "--autopilot-compid: '0' is outside \[1, 255\]" "$NODE" --autopilot-compid 0
    expect 105 "--peer-sysid: '256' is outside \[0, 255\]" "$NODE" --peer-sysid 256
    # Valid ids reach the node sar-hil starts: its setpoints go to the harness.
    expect 0 "setpoints [1-9][0-9]* to 42/7, 0 elsewhere" $H --link --sysid 42 --compid 7 --plan-iters 300
    expect 0 "1 runs in" "$EXP" --link --link-transport udp --sysid 42 --compid 7 --scenarios D --replicates 1 \
        --strategies greedy --plan-iters 300 --update-iters 3 --t-max 10 -q --out "$T/e" ;;
  not_reached)
    expect 0 "lawnmower +half-time +not reached" $H --strategies lawnmower --t-max 5 ;;
  progress_plain)
    # stderr is a file here, not a terminal: plain lines, no carriage returns.
    "$EXP" --scenarios A --strategies lawnmower --replicates 2 --t-max 5 -j 1 --out "$T/e" 2>"$T/err" >/dev/null
    if grep -q "$(printf '\r')" "$T/err"; then echo "FAIL: carriage return in a non-terminal progress output"; fails=$((fails + 1)); fi
    expect 0 "sar-experiment: 2/2 runs" cat "$T/err" ;;
  precompute_report)
    expect 0 "map: 4\.2 % of the window is unmapped .*counted as field" "$PRE" "$S/data/missions/bayreuth.toml" -o "$T/b.sarpack"
    # A coefficient listed by name only gets the default prior, reported as such
    # (the bundled missions now state every prior; [checks] off: N(0, 10^2) is absurd on purpose).
    sed -e 's#\.\./maps/#'"$S"'/data/maps/#' -e 's/{ name = "road", mean = 0.5, sd = 1.0 }/"road"/' \
        -e 's/^\[checks\].*/[checks]\nenabled = false/' "$S/data/missions/bayreuth.toml" > "$T/def.toml"
    expect 0 "road ~ N\(0, 10\^2\) \(default\)" "$PRE" "$T/def.toml" -o "$T/d.sarpack"
    expect 0 "map: 32\.8 % of the window is unmapped" "$PRE" "$S/data/missions/kotka.toml" -o "$T/k.sarpack"
    cp "$T/out" "$T/rep"; expect 0 "warning: more than a quarter of the window is unmapped" cat "$T/rep"
    sed -e 's#\.\./maps/#'"$S"'/data/maps/#' -e 's/^nx = 26/cell_m = 80.0\nnx = 26/' "$S/data/missions/kotka.toml" > "$T/cell.toml"
    expect 1 "cell.toml: \[map\] cell_m: give either cell_m .* or nx and ny, not both" "$PRE" "$T/cell.toml" -o "$T/c.sarpack"
    sed -e 's/^name = "kotka"/name = "a_name_of_twenty_ch"/' -e 's#\.\./maps/#'"$S"'/data/maps/#' "$S/data/missions/kotka.toml" > "$T/name.toml"
    expect 1 "name.toml:[0-9]+: key 'name': 'a_name_of_twenty_ch' has 19 characters; a mission name has 1 to 15" \
        "$PRE" "$T/name.toml" -o "$T/n.sarpack" ;;
  *) echo "unknown case $CASE"; exit 2 ;;
esac
[ $fails -eq 0 ] && echo "PASS $CASE" || { echo "FAILED $CASE: $fails"; exit 1; }
