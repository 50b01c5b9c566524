#!/usr/bin/env bash
# CI check: a study split over a Slurm job array (examples/slurm/study.sbatch, 4 tasks) and
# merged gives the same table as the study run locally in one go.
#
#   .ci/slurm-study.sh HYPERBEAM_BIN STUDY_FILE
#
# Root (it installs and starts a single-node Slurm with .ci/slurm.sh, stopped again on exit).
# HYPERBEAM_VENV must point to a virtual environment with .ci/python-requirements.txt (pyarrow).
# Work directory: $SLURM_STUDY_WORK (default target/slurm-study), kept for inspection; the
# array must finish within $SLURM_STUDY_TIMEOUT seconds (default 3600).
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 HYPERBEAM_BIN STUDY_FILE" >&2
  exit 2
fi
SLURM_T0=$EPOCHREALTIME
bin=$(realpath -e "$1") || { echo "slurm-study: no binary $1" >&2; exit 2; }
study=$(realpath -e "$2") || { echo "slurm-study: no study file $2" >&2; exit 2; }
[ -x "$bin" ] || { echo "slurm-study: $bin is not executable" >&2; exit 2; }
py=${HYPERBEAM_VENV:?slurm-study: set HYPERBEAM_VENV (a venv with .ci/python-requirements.txt)}/bin/python
[ -x "$py" ] || { echo "slurm-study: no $py" >&2; exit 2; }

cd "$(dirname "$0")/.."
# shellcheck source=.ci/slurm.sh
source .ci/slurm.sh
W=${SLURM_STUDY_WORK:-target/slurm-study}
mkdir -p "$W"
W=$(realpath "$W")
ts() { slurm_ts "$@"; }
case "$study$W$bin" in
  *,*) echo "slurm-study: paths with commas cannot go through sbatch --export" >&2; exit 2 ;;
esac

trap 'slurm_down "$W" || true' EXIT
slurm_up "$W"

# Fresh outputs (the daemons' state and logs stay).
rm -rf "$W/local" "$W/slurm"
mkdir -p "$W/log"
rm -f "$W"/log/*_*.out "$W/log/local.log"

ts "local: $bin study $study --out $W/local --jobs 2"
if ! "$bin" study "$study" --out "$W/local" --jobs 2 >"$W/log/local.log" 2>&1; then
  echo "slurm-study: the local run failed; $W/log/local.log:" >&2
  tail -40 "$W/log/local.log" >&2
  exit 1
fi
ts "local done"

print_task_logs() {
  local f
  for f in "$W"/log/*_*.out; do
    [ -e "$f" ] || { echo "(no task logs in $W/log)"; break; }
    echo "---- $f"; tail -40 "$f"
  done
}

ts "sbatch --wait --array=0-3 examples/slurm/study.sbatch"
rc=0
timeout "${SLURM_STUDY_TIMEOUT:-3600}" sbatch --wait --array=0-3 --output="$W/log/%A_%a.out" \
  --export="ALL,STUDY=$study,OUT=$W/slurm,HYPERBEAM=$bin" examples/slurm/study.sbatch || rc=$?
if [ $rc != 0 ]; then
  [ $rc = 124 ] && echo "slurm-study: the array did not finish in ${SLURM_STUDY_TIMEOUT:-3600}s" >&2
  echo "slurm-study: the job array failed (sbatch status $rc); task logs:" >&2
  print_task_logs >&2
  exit 1
fi
n=$(find "$W/log" -maxdepth 1 -name '*_*.out' | wc -l)
if [ "$n" != 4 ]; then
  echo "slurm-study: expected 4 task logs, found $n" >&2
  print_task_logs >&2
  exit 1
fi
ts "array done"

ts "merge: $bin study merge $W/slurm"
if ! "$bin" study merge "$W/slurm"; then
  echo "slurm-study: the merge failed" >&2
  exit 1
fi
for f in "$W"/local/cases.parquet "$W"/slurm/cases.parquet "$W"/slurm/cases.csv "$W"/slurm/study.json; do
  [ -s "$f" ] || { echo "slurm-study: $f is missing or empty" >&2; exit 1; }
done

"$py" .ci/compare_tables.py "$W/local/cases.parquet" "$W/slurm/cases.parquet"
ts "slurm study == local study"
