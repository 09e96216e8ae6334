#!/usr/bin/env bash
# scripts/odometry-error (issue 18): a smartLoc-format fixture whose
# odometry reads 1 % long on a straight drive at 10 m/s, so every window's
# error is 1 % of its length; the model's sigmas by hand; bad input.
set -u
script="$1"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/odometry_error_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
d="$tmp/datasets/smartloc-berlin-potsdamer-platz"
mkdir -p "$d"
python3 - "$d" <<'PY' || fail "fixture"
import math, sys
d = sys.argv[1] + "/Berlin_Potsdamer_Platz"
a, f = 6378137.0, 1 / 298.257223563
e2 = f * (2 - f)
lat, lon = math.radians(52.5048), math.radians(13.3736)
n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
x0 = (n * math.cos(lat) * math.cos(lon), n * math.cos(lat) * math.sin(lon),
      n * (1 - e2) * math.sin(lat))
with open(d + "_GT.txt", "w") as g, open(d + "_Input.txt", "w") as o:
    for i in range(0, 611):  # 0 .. 61 s at 0.1 s, 10 m/s east
        t = 0.1 * i
        e = 10.0 * t
        p = (x0[0] - e * math.sin(lon), x0[1] + e * math.cos(lon), x0[2])
        g.write("point3 %.1f %.4f %.4f %.4f 0 0 0 0 0 0 0 0 0\n" % ((t,) + p))
        o.write("odom3 %.1f 10.1 0 0 0 0 0 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n" % t)
        o.write("pseudorange3 %.1f 2e7 25 1 2 3 5 1 45 40\n" % t)
PY
out=$(python3 "$script" --datasets "$tmp/datasets") || fail "exit $?: $out"
# T = 10 s: 6 windows of 100 m, error +1.00 m each (std 0); model
# 0.011 sqrt(100 * 1.5) = 0.13, 0.011 sqrt(100 * 100) = 1.10.
echo "$out" | grep -q '| 10 | 6 | 100.0 | +1.00 / 0.00 / 1.00 | 1.00 % | 0.13 / 1.10 |' ||
  fail "T = 10 row: $out"
echo "$out" | grep -q '| 30 | 2 | 300.0 | +3.00 / 0.00 / 3.00 | 1.00 % | 0.23 / 1.91 |' ||
  fail "T = 30 row: $out"
out=$(python3 "$script" --datasets "$tmp/datasets" --drift_fraction 0.02) || fail "exit $?"
echo "$out" | grep -q '| 10 | 6 | 100.0 | +1.00 / 0.00 / 1.00 | 1.00 % | 0.24 / 2.00 |' ||
  fail "--drift_fraction: $out"
# Bad input.
err=$(python3 "$script" --datasets "$tmp/nope" 2>&1)
[ $? -eq 2 ] && echo "$err" | grep -q "$tmp/nope/smartloc-berlin-potsdamer-platz/Berlin_Potsdamer_Platz_Input.txt" ||
  fail "missing data: $err"
err=$(python3 "$script" --datasets "$tmp/datasets" --drift_fraction 0 2>&1)
[ $? -eq 1 ] && echo "$err" | grep -q "must be > 0" || fail "bad fraction: $err"
echo "odom3 1.0 x" >> "$d/Berlin_Potsdamer_Platz_Input.txt"
err=$(python3 "$script" --datasets "$tmp/datasets" 2>&1)
[ $? -eq 2 ] && echo "$err" | grep -q "Berlin_Potsdamer_Platz_Input.txt:1223: bad odom3 line" ||
  fail "bad line: $err"
echo "PASS"
