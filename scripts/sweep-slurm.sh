#!/usr/bin/env bash
# Slurm job array for a large w x b sweep: each array task runs one shard,
# then a dependent job merges them.
#   sbatch --array=1-16 scripts/sweep-slurm.sh OUT_DIR DRIVE1 [DRIVE2 ...]
#   sbatch --array=1-16 scripts/sweep-slurm.sh OUT_DIR --manifest data/real.yaml
#   sbatch --dependency=afterok:<jobid> --wrap "build/apps/pgloc merge --out OUT_DIR OUT_DIR/shard-*/"
# (shard-*/: the shard folders, not the shard-K.lock files beside them;
# SWEEP_W and SWEEP_B set the grid; scripts/test-slurm runs all of this.)
#SBATCH --job-name=pgloc-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
set -euo pipefail
OUT="$1"; shift
K="${SLURM_ARRAY_TASK_ID:?run as a job array}"
# PGLOC_SHARDS: the N of a first submission, when rerunning some tasks
# (--array=3,7: SLURM_ARRAY_TASK_COUNT is 2 then).
N="${PGLOC_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run as a job array}}"
PGLOC="${PGLOC:-build/apps/pgloc}"
"$PGLOC" sweep --shard "$K/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --w "${SWEEP_W:-500,1000,1500,2000,2500}" \
  --b "${SWEEP_B:-5,10,20,25,40,50,66,100,111,125,142,166,200,250,333,500}" \
  --out "$OUT/shard-$K" "$@"
