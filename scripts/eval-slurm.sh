#!/usr/bin/env bash
# Slurm job array for `pgloc eval` over a large drive batch: array task K of
# N evaluates the K-th contiguous group of the manifest's drives, then a
# dependent job merges the per-drive rows into one table.
#   sbatch --array=1-16 scripts/eval-slurm.sh OUT_DIR --manifest data/real.yaml [flags]
#   sbatch --dependency=afterany:<jobid> --wrap "build/apps/pgloc merge --out OUT_DIR OUT_DIR/shard-*/"
# (afterany: a task whose drive failed still wrote its table; the merge
# lists the failed entries and fails on a missing shard.)
#SBATCH --job-name=pgloc-eval
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
set -euo pipefail
OUT="$1"; shift
K="${SLURM_ARRAY_TASK_ID:?run as a job array}"
# PGLOC_SHARDS: the N of a first submission, when rerunning some tasks
# (--array=3,7: SLURM_ARRAY_TASK_COUNT is 2 then).
N="${PGLOC_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run as a job array}}"
PGLOC="${PGLOC:-build/apps/pgloc}"
"$PGLOC" eval --shard "$K/$N" --out "$OUT/shard-$K" "$@"
