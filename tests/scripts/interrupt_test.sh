#!/usr/bin/env bash
# Interrupted commands (issue 6, issue 16 items 2, 3, 8). Deterministic: the
# run stops itself at a named point (PGLOC_TEST_STOP_AT=<point>:<action>[@n],
# lib/io/text/atomic_file.h), and a stopped holder says so through a FIFO
# (PGLOC_TEST_STOP_READY): no sleep, no polling, no timeout races a process.
#  - SIGINT during `pgloc eval`: exit 130 with a message; an earlier run
#    folder is untouched; nothing of the interrupted run is left (its staged
#    folder <out>.tmp.<pid> is removed), the final table it did not reach is
#    absent.
#  - SIGTERM during `eval --overwrite` of an existing folder: exit 143, the
#    old folder byte for byte; an injected write error: exit 2, same.
#  - SIGKILL before the swap: the old folder stays; the stale <out>.tmp.<pid>
#    is removed by the next run, which then replaces the folder as a whole.
#  - A second command on a folder in use fails at once: exit 2, naming the
#    folder and the holder's pid.
#  - `sweep` stopped by SIGTERM exits 143 (SIGINT 130) after exactly its
#    second row, and resumes with those two done.
set -u
pgloc="$1"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/interrupt_test.XXXXXX")
holder=""
trap '[ -n "$holder" ] && kill -CONT "$holder" 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
digest() { (cd "$1" && find . -type f -exec sha256sum {} + | sort); }

"$pgloc" simulate --suite short --seed 1 --out "$tmp/sim" >/dev/null || fail "simulate"
d1="$tmp/sim/short-01-highway-underpass"
d2="$tmp/sim/short-08-urban"
"$pgloc" eval --out "$tmp/prev" "$d1" >/dev/null 2>&1 || fail "first eval"
before=$(digest "$tmp/prev")

# SIGINT after the first drive's folder is written.
PGLOC_TEST_STOP_AT=drive_written:INT "$pgloc" eval --out "$tmp/new" "$d1" "$d2" \
  >"$tmp/out.log" 2>"$tmp/err.log"
rc=$?
[ "$rc" -eq 130 ] || fail "exit code $rc, expected 130 (stderr: $(cat "$tmp/err.log"))"
grep -q "pgloc: interrupted: stopped before finishing" "$tmp/err.log" || fail "no interrupt message: $(cat "$tmp/err.log")"
[ -e "$tmp/new" ] && fail "the interrupted eval left $tmp/new: $(ls -R "$tmp/new")"
ls -d "$tmp"/new.tmp.* 2>/dev/null && fail "the interrupted eval left its staged folder"
[ "$before" = "$(digest "$tmp/prev")" ] || fail "the earlier run folder changed"
echo "ok: SIGINT: 130, nothing left, earlier results untouched"

# SIGTERM and an injected write error while replacing an existing folder.
for stop in drive_written:TERM staged:TERM staged:error; do
  PGLOC_TEST_STOP_AT=$stop "$pgloc" eval --overwrite --models g1 --out "$tmp/prev" "$d1" \
    >/dev/null 2>"$tmp/err.log"
  rc=$?
  want=143; [ "${stop#*:}" = error ] && want=2
  [ "$rc" -eq "$want" ] || fail "$stop: exit code $rc, expected $want ($(cat "$tmp/err.log"))"
  [ "$before" = "$(digest "$tmp/prev")" ] || fail "$stop: the previous run folder changed (a mix of two runs)"
  ls -d "$tmp"/prev.tmp.* 2>/dev/null && fail "$stop: a staged folder was left"
done
grep -q "injected failure at 'staged'" "$tmp/err.log" || fail "no error message: $(cat "$tmp/err.log")"
echo "ok: SIGTERM 143 and a write error 2 leave the previous run as it was"

# SIGKILL just before the swap: the old run stays, the staged folder is stale.
PGLOC_TEST_STOP_AT=staged:KILL "$pgloc" eval --overwrite --models g1 --out "$tmp/prev" "$d1" \
  >/dev/null 2>&1
rc=$?
[ "$rc" -eq 137 ] || fail "SIGKILL: exit code $rc"
[ "$before" = "$(digest "$tmp/prev")" ] || fail "SIGKILL: the previous run folder changed"
stale=$(ls -d "$tmp"/prev.tmp.* 2>/dev/null | wc -l)
[ "$stale" -eq 1 ] || fail "SIGKILL should leave one stale staged folder, found $stale"
"$pgloc" eval --overwrite --models g1 --out "$tmp/prev" "$d1" >/dev/null 2>&1 || fail "eval after SIGKILL"
ls -d "$tmp"/prev.tmp.* 2>/dev/null && fail "the stale staged folder was not removed"
grep -q "g1" "$tmp/prev/table.md" || fail "the new run did not replace the folder"
[ -e "$tmp/prev/$(basename "$d1")/metrics.json" ] || fail "the new run folder is incomplete"
echo "ok: SIGKILL leaves the previous run; the next run removes the stale folder"

# Two commands on one folder: the holder stops itself (SIGSTOP) with the
# lock held, after writing "stopped <pid>" to the FIFO; the wrapper writes
# "exited <rc>" when the run ends, so the read below returns whether or not
# the holder reached its stop point. The second command fails at once
# naming the folder and the pid.
ready="$tmp/ready.fifo"
mkfifo "$ready" || fail "mkfifo"
(
  PGLOC_TEST_STOP_READY="$ready" PGLOC_TEST_STOP_AT=staged:STOP \
    "$pgloc" run --overwrite --out "$tmp/one" "$d1" >/dev/null 2>&1
  rc=$?
  echo "exited $rc" >"$ready"
  exit "$rc"
) &
wrapper=$!
read -r word holder <"$ready"
[ "$word" = stopped ] || fail "the first run never reached its stop point (it $word with $holder)"
# It wrote the line just before raise(SIGSTOP): wait for that (certain,
# immediate) state, so the SIGCONT below cannot come before the stop.
until [ "$(awk '{print $3}' "/proc/$holder/stat" 2>/dev/null)" = T ]; do
  [ -e "/proc/$holder" ] || fail "pid $holder exited instead of stopping"
  sleep 0.01
done
for cmd in "run --data $d2" "run --stream --mode hopping --data $d2" "eval $d2" "sweep --w 600 --b 100 $d2" "compare $d2"; do
  # shellcheck disable=SC2086
  "$pgloc" $cmd --overwrite --out "$tmp/one" >/dev/null 2>"$tmp/err.log"
  rc=$?
  [ "$rc" -eq 2 ] || fail "$cmd on a folder in use: exit $rc, expected 2 ($(cat "$tmp/err.log"))"
  grep -q "$tmp/one: in use by another pgloc command (pid $holder" "$tmp/err.log" \
    || fail "$cmd: message does not name the folder and pid: $(cat "$tmp/err.log")"
done
kill -CONT "$holder"
holder=""
read -r word rc <"$ready"
wait "$wrapper"
[ "$word $rc" = "exited 0" ] || fail "the first run failed after SIGCONT: $word $rc"
[ -e "$tmp/one/metrics.json" ] || fail "the first run's folder is missing"
echo "ok: a second command on a folder in use exits 2 naming the folder and pid"

# sweep: SIGTERM 143, SIGINT 130, after saving exactly its second row of
# three; the rerun resumes with two done.
for sig in TERM:143 INT:130; do
  PGLOC_TEST_STOP_AT=sweep_row:${sig%:*}@2 "$pgloc" sweep --jobs 1 --w 600 --b 40,100,300 \
    --out "$tmp/sweep_${sig%:*}" "$d1" >/dev/null 2>"$tmp/err.log"
  rc=$?
  [ "$rc" -eq "${sig#*:}" ] || fail "sweep SIG${sig%:*}: exit $rc, expected ${sig#*:} ($(cat "$tmp/err.log"))"
  grep -q "run the same command again to resume" "$tmp/err.log" || fail "sweep: no resume hint: $(cat "$tmp/err.log")"
  grep -q "1 configurations not finished" "$tmp/err.log" || fail "sweep: not stopped after its second row: $(cat "$tmp/err.log")"
  "$pgloc" sweep --jobs 1 --w 600 --b 40,100,300 --out "$tmp/sweep_${sig%:*}" "$d1" >"$tmp/out.log" 2>&1 \
    || fail "sweep resume: $(cat "$tmp/out.log")"
  grep -q "3 configurations in this shard, 2 already done" "$tmp/out.log" || fail "sweep did not resume: $(cat "$tmp/out.log")"
done
echo "ok: sweep exits 143 on SIGTERM, 130 on SIGINT, after exactly two rows, and resumes"
