#!/usr/bin/env bash
# scripts/peer-librsf (issue 18): its scorer on fixtures with known errors,
# its bad-input messages, and `run` end to end with a stand-in App_GNSS.
set -u
script="$1"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/peer_librsf_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Truth: 101 epochs at 0.2 s near Potsdamer Platz, moving north-east. The
# estimate: the truth moved 3 m east in the local ENU plane (estimate A), or
# +3 m / -3 m east on alternate epochs (estimate B).
python3 - "$tmp" <<'PY' || fail "fixture"
import math, sys
d = sys.argv[1]
a, f = 6378137.0, 1 / 298.257223563
e2 = f * (2 - f)
def ecef(lat, lon, h):
    la, lo = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - e2) + h) * math.sin(la))
def east(lat, lon, h, m):
    lo = math.radians(lon)
    x, y, z = ecef(lat, lon, h)
    return x - m * math.sin(lo), y + m * math.cos(lo), z
with open(d + "/gt.txt", "w") as g, open(d + "/a.txt", "w") as A, open(d + "/b.txt", "w") as B:
    for i in range(101):
        lat, lon, t = 52.5048 + i * 1e-5, 13.3736 + i * 1e-5, 0.2 * i
        g.write("point3 %.3f %.4f %.4f %.4f 0 0 0 0 0 0 0 0 0\n" % ((t,) + ecef(lat, lon, 40)))
        A.write("point3 %.3f %.4f %.4f %.4f 0 0 0 0 0 0 0 0 0\n" % ((t,) + east(lat, lon, 40, 3.0)))
        A.write("angle %.3f 0.5 0\n" % t)  # other states interleave in libRSF output
        B.write("point3 %.3f %.4f %.4f %.4f 0 0 0 0 0 0 0 0 0\n" % ((t,) + east(lat, lon, 40, 3.0 if i % 2 else -3.0)))
PY

out=$(python3 "$script" score --estimate "$tmp/a.txt" --truth "$tmp/gt.txt") || fail "score a: $out"
# 3 m east, seen in UTM 33N (grid scale ~0.9997 here): RMSE = Acc = Max ~ 3.00, Prec ~ 0.
echo "$out" | grep -q "3.00 / 3.00 / 3.00 / 0.00  (n 101)" || fail "constant offset: $out"
out=$(python3 "$script" score --estimate "$tmp/b.txt" --truth "$tmp/gt.txt") || fail "score b: $out"
# +-3 m: RMSE 3, Max 3, Acc = |mean| = 3/101 = 0.03, Prec = sqrt(sum (e-mean)^2/(n-1)) = 3.01.
echo "$out" | grep -q "3.00 / 3.00 / 0.03 / 3.01  (n 101)" || fail "alternating offset: $out"

# Outside the truth's span is not scored; a gap over 1.5 s is not bridged.
sed -n '1,50p;60,101p' "$tmp/gt.txt" > "$tmp/gt_gap.txt"
out=$(python3 "$script" score --estimate "$tmp/a.txt" --truth "$tmp/gt_gap.txt" --json) || fail "gap: $out"
echo "$out" | grep -q '"skipped_no_truth": 9' || fail "the 9 epochs inside a 2 s truth gap must be skipped: $out"

# Bad input: file, line and field named, exit 2.
printf 'point3 0.0 1 2\n' > "$tmp/bad.txt"
out=$(python3 "$script" score --estimate "$tmp/bad.txt" --truth "$tmp/gt.txt" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "short line: exit $rc, want 2"
echo "$out" | grep -q "bad.txt:1: field 'point3'" || fail "short line message: $out"
out=$(python3 "$script" score --estimate "$tmp/none.txt" --truth "$tmp/gt.txt" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "missing file: exit $rc, want 2 ($out)"
python3 "$script" score --bogus >/dev/null 2>&1; rc=$?
[ $rc -eq 1 ] || fail "bad option: exit $rc, want 1"

# run, end to end: a stand-in App_GNSS (CONFIG INPUT OUTPUT) that writes
# estimate A whatever the input; both variants scored, scores.json written.
mkdir -p "$tmp/build/applications" "$tmp/data/smartloc-berlin-potsdamer-platz"
printf '#!/bin/sh\ncp "%s" "$3"\n' "$tmp/a.txt" > "$tmp/build/applications/App_GNSS"
chmod +x "$tmp/build/applications/App_GNSS"
d="$tmp/data/smartloc-berlin-potsdamer-platz"
for f in Berlin_Potsdamer_Platz_Input.txt Berlin_Potsdamer_Platz_RTK_Input.txt; do
  printf 'odom3 0 5 0 0 0 0 0 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n' > "$d/$f"
done
cp "$tmp/gt.txt" "$d/Berlin_Potsdamer_Platz_GT.txt"
cp "$tmp/gt.txt" "$d/Berlin_Potsdamer_Platz_RTK_GT.txt"
touch "$tmp/c.yaml"
out=$(python3 "$script" run --librsf-build "$tmp/build" --config "$tmp/c.yaml" --datasets "$tmp/data" \
      --out "$tmp/run" --odom-sigma-scale 3) || fail "run: $out"
[ "$(echo "$out" | grep -c "3.00 / 3.00 / 3.00 / 0.00  (n 101)")" -eq 2 ] || fail "run output: $out"
[ -s "$tmp/run/scores.json" ] || fail "no scores.json"
# --odom-sigma-scale 3: every odometry variance x9.
grep -q "^odom3 0 5 0 0 0 0 0 0.0225 0.0081 0.0081 3.6e-05" "$tmp/run/plain_input.txt" || \
  fail "odometry sigmas not scaled: $(cat "$tmp/run/plain_input.txt")"
out=$(python3 "$script" run --librsf-build "$tmp/nobuild" --config "$tmp/c.yaml" --datasets "$tmp/data" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "missing App_GNSS: exit $rc, want 2"
echo "$out" | grep -q "App_GNSS: not found" || fail "missing App_GNSS message: $out"
echo "ok"
