#!/bin/bash
# One shard of a hyperbeam study per Slurm array task; adapt the #SBATCH lines to your cluster.
#
# Submit from the directory the paths are relative to (the job starts there), after creating the
# log directory (Slurm does not create it: a task whose --output directory is missing fails
# without a log):
#
#   mkdir -p slurm-logs
#   STUDY=scenarios/onset-vs-accel-burn.study.toml OUT=study-out HYPERBEAM=$PWD/target/release/hyperbeam \
#     sbatch examples/slurm/study.sbatch
#
# sbatch passes the submitting shell's environment to the tasks (--export=ALL is the default), so
# STUDY, OUT and HYPERBEAM set as above reach the script; or pass them explicitly with
# `sbatch --export=ALL,STUDY=...,OUT=...`. Options on the command line override the #SBATCH
# lines below, e.g. `sbatch --array=0-15 --cpus-per-task=8 examples/slurm/study.sbatch`.
#
# Task i of an array of N runs shard i/N of the cases. The array must be 0-(N-1) (a throttle such
# as --array=0-63%8 is fine; a step or a list such as 1,3,5 is refused unless SHARDS is set, see
# below). OUT must be on a file system every node sees, and so must HYPERBEAM and STUDY (with
# the vehicle and table files it refers to).
#
# When every task has finished, merge the shards:
#
#   hyperbeam study merge study-out
#
# which writes study-out/cases.parquet, study-out/cases.csv and study-out/study.json. Or let
# Slurm run the merge once the whole array succeeded:
#
#   jid=$(sbatch --parsable examples/slurm/study.sbatch); jid=${jid%%;*}
#   sbatch --dependency=afterok:$jid --output=slurm-logs/merge_%j.out \
#     --wrap "$PWD/target/release/hyperbeam study merge study-out"
#
# A failed task makes `sbatch --wait` exit non-zero and keeps an afterok merge from running.
# To rerun only shard i of N, give N explicitly (the array size would be 1):
#
#   SHARDS=4 sbatch --array=2 examples/slurm/study.sbatch
#
#SBATCH --job-name=hyperbeam-study
#SBATCH --array=0-3
# One core per task is enough to try it out; raise it on real nodes (hyperbeam --jobs follows it).
#SBATCH --cpus-per-task=1
# %x job name, %A array job id, %a task index. The directory must exist before submitting.
#SBATCH --output=slurm-logs/%x_%A_%a.out
# Most clusters also want a time limit, a memory request and a partition or account, e.g.:
##SBATCH --time=01:00:00
##SBATCH --mem-per-cpu=2G
##SBATCH --partition=compute
set -euo pipefail

STUDY=${STUDY:-scenarios/onset-vs-accel-burn.study.toml}
OUT=${OUT:-study-out}
HYPERBEAM=${HYPERBEAM:-hyperbeam}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "study.sbatch: not an array task; submit it with sbatch (--array=0-(N-1))" >&2
  exit 2
fi
# Shard count: the array size, or SHARDS when rerunning some tasks of a larger array.
if [ -n "${SHARDS:-}" ]; then
  if ! [ "$SLURM_ARRAY_TASK_ID" -lt "$SHARDS" ]; then
    echo "study.sbatch: task $SLURM_ARRAY_TASK_ID is not a shard of SHARDS=$SHARDS" >&2
    exit 2
  fi
elif [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] ||
     [ "${SLURM_ARRAY_TASK_MAX:-}" != $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
  echo "study.sbatch: the array must be 0-$((SLURM_ARRAY_TASK_COUNT - 1)) for" \
    "$SLURM_ARRAY_TASK_COUNT shards, got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}" \
    "(set SHARDS=N to rerun some tasks of an array of N)" >&2
  exit 2
fi
SHARDS=${SHARDS:-$SLURM_ARRAY_TASK_COUNT}

echo "hyperbeam-study: shard $SLURM_ARRAY_TASK_ID/$SHARDS of $STUDY -> $OUT" \
  "(job ${SLURM_ARRAY_JOB_ID:-?}, host $(hostname), ${SLURM_CPUS_PER_TASK:-1} cpus)"
# --resume: a rerun or a requeued task keeps what the shard finished before and runs the rest
# (on an empty --out it changes nothing). exec: the task's exit code is hyperbeam's.
exec "$HYPERBEAM" study "$STUDY" --out "$OUT" --resume \
  --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-1}"
