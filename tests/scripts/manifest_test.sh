#!/usr/bin/env bash
# pgloc eval/sweep --manifest from the command line (issue 20): the shipped
# manifests read, exit codes (2 for a failed entry, the rest still run; 1
# for --manifest with --data or on another command), the entry named by
# file, line and name; data/real.yaml on the real drives when they are here.
set -u
pgloc="$1"; repo="$2"; shared="$repo/../shared/datasets"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/manifest_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cat > "$tmp/m.yaml" <<'YAML'
manifest: 1
root: .
drives:
  - name: short-2
    sim: {suite: short, drive: 2, seed: 3}
  - name: gone
    path: nowhere
YAML
"$pgloc" eval --manifest "$tmp/m.yaml" --out "$tmp/e" > "$tmp/out" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "eval with a missing entry: exit $rc, want 2"
grep -q "m.yaml:6: entry 'gone'" "$tmp/out" || fail "missing entry not named: $(cat "$tmp/out")"
grep -q "^short-2,g2," "$tmp/e/table.csv" || fail "the other drive did not run"
"$pgloc" eval --manifest "$tmp/m.yaml" --data x --out "$tmp/f" > "$tmp/out" 2>&1
rc=$?; [ $rc -eq 1 ] || fail "--manifest with --data: exit $rc, want 1"
grep -q "cannot be combined" "$tmp/out" || fail "no message for --manifest + --data"
"$pgloc" run --manifest "$tmp/m.yaml" --out "$tmp/g" > "$tmp/out" 2>&1
rc=$?; [ $rc -eq 1 ] || fail "run --manifest: exit $rc, want 1"
"$pgloc" eval --manifest "$tmp/none.yaml" --out "$tmp/h" > "$tmp/out" 2>&1
rc=$?; [ $rc -eq 2 ] || fail "missing manifest: exit $rc, want 2"
"$pgloc" eval --manifest "$tmp/m.yaml" --shard 3/2 --out "$tmp/i" > "$tmp/out" 2>&1
rc=$?; [ $rc -eq 1 ] || fail "--shard 3/2: exit $rc, want 1"

# The shipped manifests: the paper suite's drives are 30-50 min, so only
# shard 8/8 (its last drive) runs; real.yaml runs whole where the data is.
"$pgloc" eval --manifest "$repo/data/paper-suite.yaml" --shard 8/8 --out "$tmp/p" > "$tmp/out" 2>&1 \
  || fail "data/paper-suite.yaml shard 8/8: $(tail -3 "$tmp/out")"
grep -q "^sim-08-urban,gnss," "$tmp/p/table.csv" || fail "paper suite drive 8 missing"
grep -q '"entries":8' "$tmp/p/eval_shard.json" || fail "paper suite is not 8 entries"
if [ -d "$shared" ]; then
  "$pgloc" eval --manifest "$repo/data/real.yaml" --datasets "$shared" --out "$tmp/r" > "$tmp/out" 2>&1 \
    || fail "data/real.yaml: $(tail -5 "$tmp/out")"
  for d in ppc-nagoya smartloc-berlin smartloc-berlin-rtk ppc-nagoya-raw; do
    grep -q "^$d,g2," "$tmp/r/table.csv" || fail "data/real.yaml: no row for $d"
  done
  # The RTK variant override took effect: other GNSS figures than the default.
  a=$(grep "^smartloc-berlin,gnss," "$tmp/r/table.csv"); b=$(grep "^smartloc-berlin-rtk,gnss," "$tmp/r/table.csv")
  [ "${a#*,}" != "${b#*,}" ] || fail "smartloc_variant: RTK changed nothing"
else
  echo "data/real.yaml not run: no $shared"
fi
echo "manifest_test: PASS"
