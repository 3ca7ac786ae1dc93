#!/usr/bin/env bash
# A ballpass study as a Slurm job array: every array task runs one shard of
# the study (one GPU each) into $OUT/shard-$SLURM_ARRAY_TASK_ID; a second job
# merges the shards when all of them have finished.
#
# Submit (from the folder the paths below are relative to):
#
#   export STUDY=examples/studies/fig13-speed.toml OUT=runs/fig13
#   jid=$(sbatch --parsable --array=1-8 examples/slurm/study-array.sh)
#
# Merge afterwards, as a job that starts only when every task succeeded
# (afterok on an array job waits for all of its tasks; the glob is expanded
# when the merge job runs, since it is quoted here):
#
#   sbatch --dependency=afterok:$jid --gres=none --job-name=ballpass-merge \
#          --wrap="${BALLPASS:-ballpass} merge $OUT/shard-* --out $OUT/merged"
#
# or by hand once `squeue -j $jid` is empty:
#
#   ballpass merge "$OUT"/shard-* --out "$OUT"/merged
#
# $OUT/merged then holds results.csv/.parquet, summary.json and the plots of
# the whole study, identical to a single-process `ballpass study` run.
#
# Configuration, by environment variables (sbatch passes the submitting
# shell's environment to the job):
#   STUDY             the study file (required)
#   OUT               output folder; shard K writes $OUT/shard-K (default: ballpass-study)
#   BALLPASS          the ballpass binary (default: `ballpass` on PATH)
#   BALLPASS_BACKEND  auto | gpu | cpu | cpu-f32 (default: auto, which takes the task's GPU)
#   BALLPASS_ARGS     further arguments for `ballpass study`, e.g. "--chunk 256"
#
# The #SBATCH lines below are defaults: options on the sbatch command line
# (or SBATCH_* variables, e.g. SBATCH_GRES) override them. On a node without
# GPUs (or to run the CPU backend) drop the GPU request with `--gres=none`;
# change the number of shards with `--array=1-N`.
#
# Shards: ballpass reads SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and
# SLURM_ARRAY_TASK_COUNT and runs shard (ID − MIN + 1) of COUNT, i.e. chunks c
# with c mod COUNT = ID − MIN. That needs a contiguous range (1-N, or 0-N; a
# `%limit` throttle is fine); steps (1-8:2) and lists (1,3,5) are refused
# below. Any N works; shards beyond the number of chunks have nothing to do.
#
# Resuming: every finished chunk is committed under $OUT/shard-K/chunks/, so
# resubmitting the same array (or `scontrol requeue`) skips finished chunks.
# Keep the chunk size (the study's [study] chunk, or --chunk) unchanged
# between the shards and across reruns.
#
#SBATCH --job-name=ballpass-study
#SBATCH --array=1-4
#SBATCH --gres=gpu:1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --output=ballpass-study-%A_%a.out

set -euo pipefail

BALLPASS="${BALLPASS:-ballpass}"
OUT="${OUT:-ballpass-study}"
BALLPASS_BACKEND="${BALLPASS_BACKEND:-auto}"
: "${STUDY:?set STUDY to the study file (export STUDY=... before sbatch)}"

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
    echo "study-array.sh: not running as a Slurm array task (SLURM_ARRAY_TASK_ID/COUNT unset); submit it with sbatch --array=1-N" >&2
    exit 2
fi
min="${SLURM_ARRAY_TASK_MIN:-1}"
max="${SLURM_ARRAY_TASK_MAX:-$SLURM_ARRAY_TASK_ID}"
step="${SLURM_ARRAY_TASK_STEP:-1}"
if [ "$step" != 1 ] || [ $((max - min + 1)) -ne "$SLURM_ARRAY_TASK_COUNT" ]; then
    echo "study-array.sh: the array must be a contiguous range such as --array=1-$SLURM_ARRAY_TASK_COUNT (got min $min, max $max, step $step, count $SLURM_ARRAY_TASK_COUNT)" >&2
    exit 2
fi

# The CPU backends and the envelope analysis use a thread pool: keep it to
# the CPUs Slurm allocated rather than every core of the node.
if [ -n "${SLURM_CPUS_PER_TASK:-}" ] && [ -z "${RAYON_NUM_THREADS:-}" ]; then
    export RAYON_NUM_THREADS="$SLURM_CPUS_PER_TASK"
fi
# The Vulkan loader wants a writable runtime folder.
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -w "${XDG_RUNTIME_DIR}" ]; then
    XDG_RUNTIME_DIR="$(mktemp -d)"
    export XDG_RUNTIME_DIR
fi

dir="$OUT/shard-$SLURM_ARRAY_TASK_ID"
echo "ballpass study $STUDY: array task $SLURM_ARRAY_TASK_ID (shard $((SLURM_ARRAY_TASK_ID - min + 1))/$SLURM_ARRAY_TASK_COUNT) on $(hostname) into $dir, backend $BALLPASS_BACKEND"
# shellcheck disable=SC2086 # BALLPASS_ARGS is split into words on purpose
exec "$BALLPASS" study "$STUDY" --out "$dir" --backend "$BALLPASS_BACKEND" ${BALLPASS_ARGS:-}
