#!/usr/bin/env bash
# scripts/figures (issue 20): bad options and broken markers are named; on a
# temp copy of README.md and docs/, a figure edited by hand, a timing cell
# emptied and a provenance line removed each fail --check naming file, line,
# table, row, column, expected and found; regenerating the copy restores the
# figure and changes nothing but the table's timing cell and provenance line;
# a cell without a command (damping's "before") is kept, while its measured
# neighbour and a figure a unit test measures (odometry drift) are checked.
#   figures_test.sh PGLOC ROOT
set -uo pipefail
PGLOC="$1"
ROOT="$2"
FIG="$ROOT/scripts/figures"
SHARED="$ROOT/../shared/datasets"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect RC NEEDLE -- CMD...: CMD exits RC and its stderr holds NEEDLE.
expect() {
  local rc="$1" needle="$2"
  shift 3
  "$@" >"$T/out" 2>"$T/err"
  local got=$?
  [ "$got" -eq "$rc" ] || fail "$* exited $got, want $rc: $(tail -3 "$T/err")"
  grep -qF -- "$needle" "$T/err" || fail "$* stderr lacks '$needle': $(tail -3 "$T/err")"
}

copy() {  # a fresh copy of the documents in $T/tree
  rm -rf "$T/tree"
  mkdir -p "$T/tree/docs"
  cp "$ROOT/README.md" "$T/tree/"
  cp "$ROOT/README.md" "$T/orig.md"  # what the copy started as
  cp "$ROOT"/docs/*.md "$T/tree/docs/"
}

# Options: exit 1, named.
expect 1 "--runs=0 is out of range: valid 1 .. 100" -- "$FIG" --pgloc "$PGLOC" --runs 0
expect 1 "unknown table 'nosuch'" -- "$FIG" --pgloc "$PGLOC" --only nosuch
expect 1 "--timings-only takes no --only, --check or --keep-timings" -- \
  "$FIG" --pgloc "$PGLOC" --timings-only --check
# --list: every table, whether --check covers it, whether it holds timings.
"$FIG" --list >"$T/list" 2>&1 || fail "--list exited $?"
grep -qE '^odometry-drift +README.md +check +- ' "$T/list" || fail "--list: $(grep odometry-drift "$T/list")"
grep -qE '^throughput +docs/scale.md +- +timings ' "$T/list" || fail "--list: $(grep throughput "$T/list")"

# Broken markers: exit 2 / 4 with file and line, before any pgloc command.
copy
sed -i 's|^<!-- /figures:memory -->$||' "$T/tree/docs/memory.md"
line=$(grep -n '^<!-- figures:memory -->$' "$T/tree/docs/memory.md" | cut -d: -f1)
expect 2 "docs/memory.md:$line: figures:memory is not closed" -- \
  "$FIG" --pgloc "$PGLOC" --root "$T/tree" --check
copy
sed -i 's|^<!-- /figures:real-drives -->$||' "$T/tree/README.md"
expect 2 "opens inside figures:real-drives" -- \
  "$FIG" --pgloc "$PGLOC" --root "$T/tree" --check
copy
printf '\n<!-- figures:no-such -->\n| a |\n| --- |\n<!-- /figures:no-such -->\n' >>"$T/tree/docs/flags.md"
expect 4 "docs/flags.md: figures:no-such: no such table in scripts/figures" -- \
  "$FIG" --pgloc "$PGLOC" --root "$T/tree" --check
grep -qF "pgloc commands" "$T/err" && fail "pgloc ran despite a broken marker"

if [ ! -d "$SHARED/ppc-nagoya" ] || [ ! -d "$SHARED/smartloc-berlin-potsdamer-platz" ]; then
  [ "$fails" -eq 0 ] || exit 1
  echo "SKIP: $SHARED (ppc-nagoya, smartLoc) missing; only the option and marker cases ran"
  exit 0
fi

# Hand edits on a copy: each one named, nothing else reported.
copy
R="$T/tree/README.md"
row="ppc-nagoya (real GNSS, semi-synthetic CAN)"
n=$(grep -nF "| $row |" "$R" | cut -d: -f1)
[ -n "$n" ] || fail "no row '$row' in README.md"
# Column 4 (global G2): bump its first figure by 0.01.
orig=$(sed -n "${n}p" "$R" | awk -F' [|] ' '{print $4}')
first=${orig%% *}
bumped=$(python3 -c "print('%.2f' % ($first + 0.01))")
edited="$bumped ${orig#* }"
python3 - "$R" "$n" "$orig" "$edited" <<'EOF'
import sys
path, n, orig, edited = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
lines = open(path).read().split("\n")
cells = lines[n - 1].split(" | ")
assert cells[3] == orig, (cells, orig)
cells[3] = edited
cells[-1] = " |"  # the solve (timing) cell emptied
lines[n - 1] = " | ".join(cells)
lines = [l for l in lines if not l.startswith("<sub>figures:graph-vs-filter ")]
open(path, "w").write("\n".join(lines))
EOF
cp "$R" "$T/edited.md"
"$FIG" --pgloc "$PGLOC" --root "$T/tree" --check --only real-drives,graph-vs-filter \
  >"$T/out" 2>"$T/err"
rc=$?
[ "$rc" -eq 4 ] || fail "--check on the edited copy exited $rc, want 4"
want="README.md:$n: table real-drives, row '$row', column 'global G2 Max / Acc / Prec': expected '$orig', found '$edited'"
grep -qF -- "$want" "$T/err" || fail "missing: $want; got: $(cat "$T/err")"
grep -qF "README.md:$n: table real-drives, row '$row', column 'solve': timing missing" "$T/err" ||
  fail "emptied timing cell not reported: $(cat "$T/err")"
grep -qF "README.md: table graph-vs-filter: no provenance line" "$T/err" ||
  fail "removed provenance line not reported: $(cat "$T/err")"
grep -qF "figures: 3 problem(s)" "$T/err" || fail "want exactly 3 problems: $(cat "$T/err")"

# Regenerating the copy restores the figure; the diff to the original is
# the timing cell and the provenance lines only.
"$FIG" --pgloc "$PGLOC" --root "$T/tree" --only real-drives --runs 1 \
  >"$T/out" 2>"$T/err" || fail "regenerate exited $?: $(tail -3 "$T/err")"
grep -qF "| $orig |" <(sed -n "${n}p" "$R") || fail "figure not restored: $(sed -n "${n}p" "$R")"
# Compared with the copy before the edits: only provenance lines and the
# last (timing, "solve") cell of real-drives' rows may differ.
python3 - "$T/orig.md" "$R" <<'EOF2' || fail "regenerate changed more than the figures"
import sys
a = [l for l in open(sys.argv[1]).read().split("\n")  # removed by hand:
     if not l.startswith("<sub>figures:graph-vs-filter ")]
b = open(sys.argv[2]).read().split("\n")
if len(a) != len(b):
    sys.exit("%d lines before, %d after" % (len(a), len(b)))
for x, y in zip(a, b):
    if x == y or (x.startswith("<sub>figures:real-drives ") and
                  y.startswith("<sub>figures:real-drives ")):
        continue
    cx, cy = x.split(" | "), y.split(" | ")
    if len(cx) == len(cy) == 8 and cx[:-1] == cy[:-1]:
        continue  # a real-drives row: its solve timing re-measured
    sys.exit("changed: %r -> %r" % (x, y))
EOF2
"$FIG" --pgloc "$PGLOC" --root "$T/tree" --check --only real-drives \
  >"$T/out" 2>"$T/err" || fail "--check after regenerate exited $?: $(tail -3 "$T/err")"
ls -a "$T/tree" | grep -q '^\.figures\.' && fail "temp file left in the tree"

# A cell with no command (the damping table's "before": code the tree no
# longer has) may be edited freely; its "after" cell and the drift that a
# unit test measures may not.
copy
python3 - "$R" <<'EOF3'
import sys
path = sys.argv[1]
lines = open(path).read().split("\n")
def edit(prefix, col, old, new):
    i = [k for k, l in enumerate(lines) if l.startswith(prefix)]
    assert len(i) == 1, (prefix, i)
    cells = lines[i[0]].split(" | ")
    assert old in cells[col], (cells, old)
    cells[col] = cells[col].replace(old, new)
    lines[i[0]] = " | ".join(cells)
edit("| ppc-nagoya `--gate off` | ", 1, "46.47", "46.00")   # before: kept
edit("| ppc-nagoya `--gate off` | ", 2, "9.94 / 3.21", "9.94 / 3.20")
edit("| harsh | ", 2, "0.59-8.45 %", "0.59-8.40 %")
open(path, "w").write("\n".join(lines))
EOF3
"$FIG" --pgloc "$PGLOC" --root "$T/tree" --check --only damping,odometry-drift \
  >"$T/out" 2>"$T/err"
rc=$?
[ "$rc" -eq 4 ] || fail "--check damping,odometry-drift exited $rc, want 4: $(tail -3 "$T/err")"
grep -qF "table damping, row 'ppc-nagoya \`--gate off\`', column 'after': expected '9.94 / 3.21 (1,980)', found '9.94 / 3.20 (1,980)'" "$T/err" ||
  fail "damping after-cell edit not reported: $(cat "$T/err")"
grep -qF "table odometry-drift, row 'harsh', column 'per drive': expected '0.59-8.45 %', found '0.59-8.40 %'" "$T/err" ||
  fail "odometry-drift edit not reported: $(cat "$T/err")"
grep -qF "figures: 2 problem(s)" "$T/err" || fail "want exactly 2 problems (the before cell is kept): $(cat "$T/err")"
grep -qF "damping: kept as written (no command): sim short seed 1" "$T/err" ||
  fail "kept rows not listed: $(cat "$T/err")"

[ "$fails" -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "figures_test: ok"
