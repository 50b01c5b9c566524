#!/usr/bin/env bash
# The study benchmark: a boost study at n = 6 (CASES cases, default 200, over the
# acceleration), run with --jobs 1 and --jobs 2. Prints, for each:
#   wall         the study's wall time;
#   sum wall_s   the sum of its cases' own run times (the table's wall_s);
#   efficiency   sum wall_s / (jobs x wall), (1 = no time lost between cases);
#   machinery    (jobs x wall - sum wall_s) / cases: what the study adds per case (checking every
#                case, building its scenario and model, writing its row), in core time;
# and the speed-up of --jobs 2 over --jobs 1 (each case already keeps ~1.4 cores busy alone:
# its frozen-time tracking runs on the other core).
#   benches/study-efficiency.sh            (HYPERBEAM=path/to/binary, CASES=N)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HYPERBEAM:-target/release/hyperbeam}")
cases=${CASES:-200}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s|\"\.\./assets|\"$PWD/assets|" scenarios/x51a-boost-ma6.toml > "$work/base.toml"
cat > "$work/bench.study.toml" <<EOF
scenario = "base.toml"
description = "benchmark: $cases boosts at n = 6"
[[parameter]]
key = "flight.accel_m_s2"
range = { start = 150.0, stop = 400.0, count = $cases }
EOF
declare -A wall
for jobs in 1 2; do
  start=$EPOCHREALTIME
  "$bin" study "$work/bench.study.toml" --out "$work/out$jobs" --jobs "$jobs" > /dev/null
  wall[$jobs]=$(awk -v a="$EPOCHREALTIME" -v b="$start" 'BEGIN { print a - b }')
  awk -F, -v wall="${wall[$jobs]}" -v jobs="$jobs" -v cases="$cases" '
    NR == 1 { next }
    { sum += $NF }   # wall_s is the last column (an error cell may hold commas)
    END {
      printf "jobs %d: %d cases, wall %.2f s, sum wall_s %.2f s, efficiency %.1f %%, machinery %.1f ms/case\n",
        jobs, cases, wall, sum, 100 * sum / (jobs * wall), 1000 * (jobs * wall - sum) / cases
    }' "$work/out$jobs/cases.csv"
done
awk -v a="${wall[1]}" -v b="${wall[2]}" 'BEGIN { printf "speed-up of --jobs 2 over --jobs 1: %.2f\n", a / b }'
