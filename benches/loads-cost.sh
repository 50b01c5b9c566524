#!/usr/bin/env bash
# What the loads cost a run: scenarios/x51a-boost-ma6.toml (6 modes, worst case on, tracking at
# 1 kHz, `run --no-mcap --no-rrd`) with `[model] aerodynamics = "piston_theory"` and
# `thrust = "follower"` against the scenario as committed. With BASELINE=path/to/old/binary it
# also pairs the committed scenario on this binary against the old one (with the new terms off
# a change to the terms must cost nothing).
# The two run in turn, A B A B …, RUNS pairs (default 11); prints each one's median wall time
# and the median of the pairs' ratios.
#   benches/loads-cost.sh            (HYPERBEAM=path/to/binary, BASELINE=…, RUNS=N)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HYPERBEAM:-target/release/hyperbeam}")
runs=${RUNS:-11}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s|\"\.\./assets|\"$PWD/assets|" scenarios/x51a-boost-ma6.toml > "$work/plain.toml"
sed 's|^preset = "paper"|preset = "paper"\naerodynamics = "piston_theory"\nthrust = "follower"|' \
  "$work/plain.toml" > "$work/loads.toml"
grep -q piston_theory "$work/loads.toml"
time_one() {
  local start=$EPOCHREALTIME
  "$1" run "$2" --out "$work/out" --no-mcap --no-rrd > /dev/null
  awk -v a="$EPOCHREALTIME" -v b="$start" 'BEGIN { print a - b }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
pairs() { # NAME_A BIN_A SCENARIO_A NAME_B BIN_B SCENARIO_B
  time_one "$2" "$3" > /dev/null # warm-up
  : > "$work/pairs"
  for _ in $(seq "$runs"); do
    a=$(time_one "$2" "$3")
    b=$(time_one "$5" "$6")
    echo "$a $b" >> "$work/pairs"
  done
  echo "$1 median wall: $(awk '{ print $1 }' "$work/pairs" | median) s"
  echo "$4 median wall: $(awk '{ print $2 }' "$work/pairs" | median) s"
  echo "ratio $1/$4, median of $runs pairs: $(awk '{ print $1 / $2 }' "$work/pairs" | median)"
}
pairs "loads" "$bin" "$work/loads.toml" "plain" "$bin" "$work/plain.toml"
if [ -n "${BASELINE:-}" ]; then
  pairs "this" "$bin" "$work/plain.toml" "baseline" "$(realpath "$BASELINE")" "$work/plain.toml"
fi
