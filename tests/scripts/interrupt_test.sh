#!/usr/bin/env bash
# SIGINT during `pgloc eval`: exit code 130 with a message saying what was
# not finished; an earlier run folder is untouched; every file the
# interrupted run left under an output name is complete (JSON parses), and
# the final table it did not reach is absent.
set -u
pgloc="$1"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/interrupt_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$pgloc" simulate --suite short --seed 1 --out "$tmp/sim" >/dev/null || fail "simulate"
"$pgloc" eval --out "$tmp/prev" "$tmp/sim/short-01-highway-underpass" >/dev/null 2>&1 || fail "first eval"
before=$(cd "$tmp/prev" && find . -type f -exec sha256sum {} + | sort)

"$pgloc" eval --table4 --out "$tmp/new" "$tmp"/sim/* >"$tmp/out.log" 2>"$tmp/err.log" &
pid=$!
# Wait until the interrupted run has written something, then interrupt it.
for _ in $(seq 1 200); do
  [ -n "$(find "$tmp/new" -name metrics.json 2>/dev/null | head -1)" ] && break
  sleep 0.05
done
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 130 ] || fail "exit code $rc, expected 130 (stderr: $(cat "$tmp/err.log"))"
grep -q "pgloc: interrupted: stopped before finishing" "$tmp/err.log" || fail "no interrupt message: $(cat "$tmp/err.log")"
[ -e "$tmp/new/table.md" ] && fail "the interrupted eval wrote its final table"
for f in $(find "$tmp/new" -name '*.json'); do
  python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$f" 2>/dev/null || fail "incomplete $f"
done
after=$(cd "$tmp/prev" && find . -type f -exec sha256sum {} + | sort)
[ "$before" = "$after" ] || fail "the earlier run folder changed"
echo "ok: interrupted with 130, earlier results untouched, no half-written outputs"
