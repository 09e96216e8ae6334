#!/usr/bin/env bash
# The pgloc command line (issue 16 items 7, 13, 14): per-command help grouped
# by topic with exit 0, only pgloc's flags, clean defaults; --version; "did
# you mean" for a mistyped flag or command; out-of-range values refused with
# the range (exit 1); the presets in configs/ still parse; the drive-layout
# message for a folder that is no drive and for --gnss without --can.
set -u
pgloc="$1"
root="$2"
# $tmp, fail and expect RC PATTERN ARGS...
. "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# Help: exit 0, grouped, only pgloc's flags, shortest defaults, ranges.
expect 0 "^pgloc run: " run --help
for topic in "Input:" "Output:" "Back end and solver:" "Graph model:" "Gate:" \
             "Hopping window \(--mode hopping\):" "Tightly coupled \(--gnss pseudorange\):"; do
  grep -qE "^$topic" "$tmp/out" || fail "run --help has no topic $topic"
done
grep -q -- "--drift_fraction=0.011 " "$tmp/out" || fail "drift_fraction default not 0.011"
grep -q "0.010999999999999999" "$tmp/out" && fail "float noise in run --help"
grep -qE -- "^  --(logtostderr|minloglevel|flagfile|tryfromenv|v|helpxml)[= ]" "$tmp/out" && fail "glog/gflags flags in run --help"
grep -q -- "--node_distance_m=1.5 .*\[0.05 .. 1000 m\]" "$tmp/out" || fail "no range for node_distance_m"
grep -q -- "--w=" "$tmp/out" && fail "sweep's --w in run --help"
lines=$(wc -l <"$tmp/out")
[ "$lines" -lt 250 ] || fail "run --help is $lines lines"
expect 0 "^Sweep:" sweep --help
grep -q -- "--w=500,1000,1500,2000,2500" "$tmp/out" || fail "sweep --help without --w"
grep -q -- "--pr_error" "$tmp/out" || fail "sweep runs drives: --pr_error belongs"
expect 0 "^Render:" render --help
grep -q -- "--node_distance_m" "$tmp/out" && fail "render --help lists run flags"
expect 0 "^pgloc vo: " help vo
expect 0 "^  run  +one drive" --help
expect 0 "usage: pgloc <command>" help

# Version: project version and git describe (or "unknown").
expect 0 "^pgloc [0-9]+\.[0-9]+\.[0-9]+ \(git [^)]+\)$" --version
expect 0 "^pgloc [0-9]+\.[0-9]+\.[0-9]+ \(git " run --version

# Typos: exit 1 with a suggestion.
expect 1 "unknown flag --modle; did you mean --model\?" run --modle g1
expect 1 "unknown flag --node_distanse_m; did you mean --node_distance_m\?" run --node_distanse_m=2
expect 1 "unknown flag --frobnicate \('pgloc run --help'" run --frobnicate
expect 1 "unknown command 'rnu'; did you mean 'run'\?" rnu --data x
expect 1 "the command comes first" --data x run

# Item 7: out-of-range values exit 1 with the range, before any work.
expect 1 "^pgloc: error: --node_distance_m=1e-06 is out of range: valid 0.05 .. 1000 m$" \
  run --data /nonexistent --node_distance_m=1e-6
expect 1 "^pgloc: error: --batch_m=1e-09 is out of range: valid 1 .. 1000000 m$" \
  run --data /nonexistent --batch_m=1e-9 --mode hopping
expect 1 "^pgloc: error: --max_iterations=0 is out of range: valid 1 .. 10000$" \
  run --data /nonexistent --max_iterations 0
expect 1 "^pgloc: error: --b=0.001 is out of range: valid 1 .. 1000000 m$" \
  sweep --b 5,0.001 --out "$tmp/sw" /nonexistent
expect 1 "^pgloc: error: --km=0 is out of range: valid 0.01 .. 10000 km$" \
  simulate --suite km --km 0 --out "$tmp/sim"
# ... also when a flagfile sets them.
printf -- "--node_distance_m=1e-6\n" >"$tmp/bad.flags"
expect 1 "--node_distance_m=1e-06 is out of range" run --flagfile="$tmp/bad.flags" --data /nonexistent

# The presets still parse (and pass the ranges): the run gets as far as the
# missing drive, exit 2.
for f in "$root"/configs/*.flags; do
  expect 2 "/nonexistent: no such file or folder" run --flagfile="$f" --data /nonexistent
done
expect 2 "/nonexistent: no such file or folder" run --nostream --data /nonexistent

# Item 13: what each layout lacks; --gnss without --can names --can.
mkdir -p "$tmp/empty"
expect 1 "not a drive folder I know \(it holds nothing\)" run --data "$tmp/empty" --out "$tmp/o"
grep -q "pgloc v1 folder: needs can.csv and gnss.csv" "$tmp/out" || fail "no pgloc v1 line"
grep -q "smartLoc folder: needs a file ending in '_Input.txt': none" "$tmp/out" || fail "no smartLoc line"
grep -q "plain variant" "$tmp/out" && fail "still the smartLoc-only message"
printf 't,lat,lon\n' >"$tmp/fixes.csv"
expect 1 "--gnss was given without --can" run --gnss "$tmp/fixes.csv" --out "$tmp/o"
grep -q "exactly one --data" "$tmp/out" && fail "old --data message"
echo "cli_test: ok"
