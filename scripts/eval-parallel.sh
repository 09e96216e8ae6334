#!/usr/bin/env bash
# GNU parallel: `pgloc eval` of a drive batch in N shards (contiguous groups
# of drives), then one merged table, as an unsharded eval writes it.
#   scripts/eval-parallel.sh 4 out/eval --manifest data/real.yaml [flags]
# (add  -S host1,host2 --workdir $PWD  to the parallel line to fan out over
# ssh; every host needs the same checkout, build and drives.) A shard whose
# drive fails still writes its table; the merge lists the failed entries and
# exits 2, and exits 1 if a shard is missing.
set -euo pipefail
N="$1"; OUT="$2"; shift 2
PGLOC="${PGLOC:-build/apps/pgloc}"
status=0
seq 1 "$N" | parallel --halt never \
  "$PGLOC" eval --shard {}/"$N" --out "$OUT/shard-{}" "$@" \
  || status=$?
"$PGLOC" merge --out "$OUT" "$OUT"/shard-*/ || exit $?
exit "$status"
