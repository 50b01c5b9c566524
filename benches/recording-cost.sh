#!/usr/bin/env bash
# What recording costs: the full boost at n = 6 with both recordings, with the MCAP only, with
# the .rrd only, and with neither, each paired with the run without recordings (farm-bench, RUNS
# pairs, default 10). Prints the medians and the ratios over the run without recordings, the
# files' sizes, and the floor that the MCAP's bytes alone set: zstd level 1 over the
# uncompressed chunks, one call per chunk (Python's zstandard, the same C library), when the
# venv with the readers is at HYPERBEAM_VENV.
#   benches/recording-cost.sh            (HYPERBEAM=path/to/binary, RUNS=N)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HYPERBEAM:-target/release/hyperbeam}")
runs=${RUNS:-10}
scenario=$PWD/scenarios/x51a-boost-ma6.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
median_wall() { awk '/^A wall s/ { print $5 }'; }
median_ratio() { awk '/^A\/B wall/ { print $4 }'; }
none="$bin run $scenario --out $work/none --no-mcap --no-rrd"
for variant in "both:" "mcap:--no-rrd" "rrd:--no-mcap"; do
  name=${variant%%:*}
  flags=${variant#*:}
  # shellcheck disable=SC2086
  report=$(farm-bench -n "$runs" --timeout 600 --vs "$none" -- \
    "$bin" run "$scenario" --out "$work/$name" $flags 2>&1)
  printf '%-5s wall %s s, over the run without recordings %s\n' \
    "$name" "$(median_wall <<< "$report")" "$(median_ratio <<< "$report")"
done
report=$(farm-bench -n "$runs" --timeout 600 -- $none 2>&1)
printf 'none  wall %s s\n' "$(median_wall <<< "$report")"
ls -l "$work/both/flight.mcap" "$work/both/flight.rrd" | awk '{ printf "%s %.1f MB\n", $NF, $5 / 1e6 }'
if [[ -n ${HYPERBEAM_VENV:-} ]]; then
  "$HYPERBEAM_VENV/bin/python" - "$work/both/flight.mcap" <<'PY'
import sys, time, zstandard
from mcap.records import Chunk
from mcap.stream_reader import StreamReader
with open(sys.argv[1], "rb") as f:
    chunks = [zstandard.ZstdDecompressor().decompress(r.data, max_output_size=r.uncompressed_size)
              for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
best = min(
    (lambda c, t: (sum(len(c.compress(x)) for x in chunks), time.perf_counter() - t)[1])(
        zstandard.ZstdCompressor(level=1), time.perf_counter())
    for _ in range(5))
print(f"MCAP: {sum(map(len, chunks)) / 1e6:.1f} MB of JSON in {len(chunks)} chunks; "
      f"zstd level 1 over them alone: {best:.3f} s (best of 5)")
PY
fi
