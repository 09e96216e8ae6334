#!/usr/bin/env bash
# GNU parallel example: N shards of a sweep on one or more hosts, then merge.
#   scripts/sweep-parallel.sh 8 out/sweep out/sim/*
#   scripts/sweep-parallel.sh 8 out/sweep --manifest data/real.yaml
# (add  -S host1,host2 --workdir $PWD  to the parallel line to fan out over
# ssh; every host needs the same checkout, build and drives.)
set -euo pipefail
N="$1"; OUT="$2"; shift 2
PGLOC="${PGLOC:-build/apps/pgloc}"
seq 1 "$N" | parallel --halt now,fail=1 \
  "$PGLOC" sweep --shard {}/"$N" --jobs 1 --out "$OUT/shard-{}" "$@"
# shard-*/: the folders only, not the shard-K.lock files beside them.
"$PGLOC" merge --out "$OUT" "$OUT"/shard-*/
