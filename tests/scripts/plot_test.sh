#!/usr/bin/env bash
# Test of scripts/plot: builds small run, hopping-run and sweep folders in a
# temp dir, runs both sub-commands, checks every PNG (exists, PNG magic
# bytes, > 5 KB, no temp files left), the metrics the script prints on a
# fixture with known errors, and that bad input gives exit code 2 with a
# message naming the file and no Python traceback.
# Skips (exit 0) when python3-matplotlib is not installed.
set -u

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
plot="$root/scripts/plot"

if ! command -v python3 >/dev/null 2>&1; then
  echo "SKIP: python3-matplotlib not installed (no python3)"
  exit 0
fi
"$plot" check >/dev/null 2>&1
rc=$?
if [ "$rc" -eq 3 ]; then
  echo "SKIP: python3-matplotlib not installed"
  exit 0
elif [ "$rc" -ne 0 ]; then
  echo "FAIL: '$plot check' exited $rc"
  "$plot" check
  exit 1
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/plot_test.XXXXXX")
if [ -n "${PLOT_TEST_KEEP:-}" ]; then echo "keeping $tmp"; else trap 'rm -rf "$tmp"' EXIT; fi
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# --- fixtures ---------------------------------------------------------------
# A 100 s drive near (0 N, 135 E), on the central meridian of UTM zone 53N,
# where UTM is, to well under a millimetre over 1 km, E = 500000 + k0*a*dlon,
# N = k0*a*(1 - e^2)*lat (lat, dlon in radians): independent of the
# script's transverse Mercator. Truth at 5 Hz; GNSS fixes at 1 Hz = truth +
# (3, 4) m in UTM, except 5 rejected fixes at truth + (30, -40) m; the fused
# trajectory (nodes at 2 Hz) = truth + (1, 0) m. Hence GNSS Max 50, fused
# Max 1, Acc 1, Prec 0, n = 100. The hopping run's online trajectory starts
# at t = 10 s (the fix is used before, as pgloc's eval does).
python3 - "$tmp" <<'EOF'
import math, os, sys
d = sys.argv[1]
a, f, k0 = 6378137.0, 1 / 298.257223563, 0.9996
e2 = f * (2 - f)
lat0, lon0 = math.radians(0.003), math.radians(135.0)

def truth(t):  # a loop of radius 300 m, 100 s per lap, plus a drift north
    th = 2 * math.pi * t / 100.0
    return 300.0 * math.cos(th), 300.0 * math.sin(th) + 2.0 * t

def latlon(x, y):
    lat = lat0 + y / (a * (1 - e2))
    lon = lon0 + x / a
    return math.degrees(lat), math.degrees(lon)

def utm(x, y):
    return 500000.0 + k0 * x, k0 * a * (1 - e2) * lat0 + k0 * y

def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as fh:
        fh.write(text)

rtk = ["# fixture truth, 5 Hz", "t,lat,lon,alt"]
for k in range(0, 5 * 100 + 1):
    t = k / 5.0
    la, lo = latlon(*truth(t))
    rtk.append("%.3f,%.12f,%.12f,10.0" % (t, la, lo))
write(d + "/drive/rtk.csv", "\n".join(rtk) + "\n")

rejected = {20, 21, 40, 60, 61}
fixes = ["t,utm_x,utm_y,epx,epy,accepted,translation_diff_m,heading_diff_deg,reason"]
for t in range(100):
    x, y = truth(t)
    bad = t in rejected
    ex, ey = (30.0, -40.0) if bad else (3.0, 4.0)
    e, n = utm(x, y)
    e, n = e + ex, n + ey
    reason = '"translation differs from odometry by 45.00 m (> 3.00)"' if bad else '""'
    fixes.append("%.3f,%.4f,%.4f,4.0,4.0,%d,1.0,-1.0,%s" % (t, e, n, 0 if bad else 1, reason))

def traj(t_start, comment):
    rows = ["# pgloc %s, UTM zone 53N (EPSG:32653); yaw in rad" % comment,
            "t,lat,lon,utm_x,utm_y,yaw"]
    for k in range(2 * t_start, 2 * 99 + 1):
        t = k / 2.0
        x, y = truth(t)
        la, lo = latlon(x + 1.0 / k0, y)
        e, n = utm(x, y)
        e += 1.0
        rows.append("%.3f,%.12f,%.12f,%.4f,%.4f,0.0" % (t, la, lo, e, n))
    return "\n".join(rows) + "\n"

for run, start in (("run", 0), ("hop", 10)):
    write(d + "/%s/fixes.csv" % run, "\n".join(fixes) + "\n")
    write(d + "/%s/trajectory.csv" % run, traj(start, "fused trajectory"))
    write(d + "/%s/metrics.json" % run, "{}\n")
write(d + "/hop/trajectory_window_final.csv", traj(10, "window-final trajectory"))

hdr = ("drive,w_m,b_m,l_m,online_max_m,online_acc_m,online_prec_m,online_rmse_m,"
       "final_max_m,final_acc_m,final_prec_m,final_rmse_m,n,windows,iterations,total_s,"
       "iteration_mean_ms,iteration_p50_ms,iteration_p99_ms,iteration_max_ms,update_rate_hz")
rows = [hdr]
for w in (1000, 1500, 2000):
    for b in (5, 10, 20, 40, 66, 100, 200, 500):
        prec = 1.5 + b / 150.0 + w / 1e5
        it_ms = 3.0 + w / 1000.0 + b / 200.0
        iters = int(3000 / b)
        rows.append("average(2),%d,%d,500,%.4f,0.6,%.4f,%.4f,%.4f,0.4,%.4f,%.4f,680,7,%d,%.4f,"
                    "%.4f,%.4f,%.4f,%.4f,%.2f" % (
                        w, b, 10 + prec, prec, prec + 0.2, 2.0, 0.46 + b / 2000.0, 0.6,
                        iters, iters * it_ms / 1000.0, it_ms, it_ms * 0.9, it_ms * 4,
                        it_ms * 6, 1000.0 / it_ms))
write(d + "/sweep/sweep_average.csv", "\n".join(rows) + "\n")
EOF
[ $? -eq 0 ] || { echo "FAIL: could not build the fixtures"; exit 1; }

# --- helpers ----------------------------------------------------------------
check_png() {  # file
  local f=$1
  if [ ! -f "$f" ]; then fail "missing $f"; return; fi
  local magic size
  magic=$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')
  [ "$magic" = "89504e470d0a1a0a" ] || fail "$f: not a PNG (magic $magic)"
  size=$(wc -c <"$f")
  [ "$size" -gt 5120 ] || fail "$f: only $size bytes (want > 5 KB)"
}
no_temp_files() {  # dir
  local left
  left=$(find "$1" -name '.*tmp*' | head -n 3)
  [ -z "$left" ] || fail "temporary files left in $1: $left"
}
expect_error() {  # description, expected text in stderr, command...
  local what=$1 want=$2
  shift 2
  "$@" >"$tmp/err.out" 2>"$tmp/err.txt"
  local rc=$?
  [ "$rc" -eq 2 ] || fail "$what: exit code $rc, want 2 ($(head -c 300 "$tmp/err.txt"))"
  grep -q -- "$want" "$tmp/err.txt" || fail "$what: stderr lacks '$want': $(head -c 300 "$tmp/err.txt")"
  if grep -q "Traceback" "$tmp/err.txt"; then fail "$what: Python traceback"; fi
}

# --- run (global) -----------------------------------------------------------
if "$plot" run "$tmp/run" --drive "$tmp/drive" >"$tmp/run.out" 2>"$tmp/run.err"; then
  for p in trajectory error_vs_time error_scatter_gnss error_scatter_fused; do
    check_png "$tmp/run/plots/$p.png"
  done
  [ ! -e "$tmp/run/plots/error_scatter_window_final.png" ] ||
    fail "window-final scatter written for a run without trajectory_window_final.csv"
  no_temp_files "$tmp/run/plots"
  grep -Eq '^GNSS +Max +50\.000 .* n=100$' "$tmp/run.out" ||
    fail "GNSS metrics: $(grep GNSS "$tmp/run.out")"
  grep -Eq '^fused +Max +1\.000 +Acc +1\.000 +Prec +0\.000 m +n=100$' "$tmp/run.out" ||
    fail "fused metrics: $(grep fused "$tmp/run.out")"
else
  fail "plot run exited $?: $(cat "$tmp/run.err")"
fi
if grep -q "Traceback\|Warning" "$tmp/run.err"; then fail "plot run stderr: $(cat "$tmp/run.err")"; fi

# --- run (hopping, --out) ---------------------------------------------------
if "$plot" run "$tmp/hop" --drive "$tmp/drive" --out "$tmp/hop_plots" >"$tmp/hop.out" 2>"$tmp/hop.err"; then
  for p in trajectory error_vs_time error_scatter_gnss error_scatter_fused error_scatter_window_final; do
    check_png "$tmp/hop_plots/$p.png"
  done
  no_temp_files "$tmp/hop_plots"
  grep -Eq '^window-final +Max .* n=100$' "$tmp/hop.out" ||
    fail "window-final metrics: $(cat "$tmp/hop.out")"
  # Before t = 10 s the fix (error 5 m) is used: fused Max 5.
  grep -Eq '^fused online +Max +5\.000 .* n=100$' "$tmp/hop.out" ||
    fail "fused online metrics: $(grep fused "$tmp/hop.out")"
else
  fail "plot run (hopping) exited $?: $(cat "$tmp/hop.err")"
fi

# --- sweep ------------------------------------------------------------------
if "$plot" sweep "$tmp/sweep" >"$tmp/sweep.out" 2>"$tmp/sweep.err"; then
  for p in fig10a_precision_vs_batch fig10b_total_time_vs_batch \
           fig11a_iteration_time_vs_batch fig11b_update_rate_vs_batch; do
    check_png "$tmp/sweep/plots/$p.png"
  done
  no_temp_files "$tmp/sweep/plots"
else
  fail "plot sweep exited $?: $(cat "$tmp/sweep.err")"
fi
"$plot" sweep "$tmp/sweep" --out "$tmp/sweep_out" >/dev/null 2>&1 || fail "plot sweep --out failed"
check_png "$tmp/sweep_out/fig11b_update_rate_vs_batch.png"

# --- bad input: exit 2, file and reason named, no traceback ------------------
mkdir -p "$tmp/bad" "$tmp/empty_dir"
expect_error "no arguments" "usage" "$plot"
expect_error "unknown sub-command" "invalid choice" "$plot" frobnicate
expect_error "run without --drive" "--drive" "$plot" run "$tmp/run"
expect_error "missing run folder" "$tmp/nope" "$plot" run "$tmp/nope" --drive "$tmp/drive"
expect_error "drive without rtk.csv" "$tmp/empty_dir/rtk.csv: no such file" \
  "$plot" run "$tmp/run" --drive "$tmp/empty_dir"
mkdir -p "$tmp/bad/nofixes"
cp "$tmp/run/trajectory.csv" "$tmp/bad/nofixes/"
expect_error "run folder without trajectory.csv" "trajectory.csv: no such file" \
  "$plot" run "$tmp/empty_dir" --drive "$tmp/drive"
expect_error "run folder without fixes.csv" "fixes.csv: no such file" \
  "$plot" run "$tmp/bad/nofixes" --drive "$tmp/drive"

cp -r "$tmp/run" "$tmp/bad/run"
awk -F, 'NR == 5 { $4 = "12abc" } { print }' OFS=, "$tmp/run/trajectory.csv" \
  >"$tmp/bad/run/trajectory.csv"
expect_error "non-numeric trajectory" "trajectory.csv: line 5, column 'utm_x': not a number: '12abc'" \
  "$plot" run "$tmp/bad/run" --drive "$tmp/drive"

cp -r "$tmp/run" "$tmp/bad/run2"
cut -d, -f1,2,3,6 "$tmp/run/trajectory.csv" >"$tmp/bad/run2/trajectory.csv"
expect_error "trajectory missing columns" "missing columns 'utm_x', 'utm_y'" \
  "$plot" run "$tmp/bad/run2" --drive "$tmp/drive"

cp -r "$tmp/run" "$tmp/bad/run3"
head -c 3000 /dev/urandom >"$tmp/bad/run3/fixes.csv"
printf '\0' >>"$tmp/bad/run3/fixes.csv"
expect_error "binary fixes.csv" "fixes.csv: binary data" \
  "$plot" run "$tmp/bad/run3" --drive "$tmp/drive"

mkdir -p "$tmp/bad/drive_nan"
sed '10s/,10.0$/,10.0/; 10s/^\([0-9.]*\),[0-9.]*,/\1,nan,/' "$tmp/drive/rtk.csv" >"$tmp/bad/drive_nan/rtk.csv"
expect_error "NaN in truth" "rtk.csv: line 10, column 'lat': not a finite number" \
  "$plot" run "$tmp/run" --drive "$tmp/bad/drive_nan"

mkdir -p "$tmp/bad/drive_back"
awk 'NR == 20 { $0 = "0.5" substr($0, index($0, ",")) } { print }' "$tmp/drive/rtk.csv" \
  >"$tmp/bad/drive_back/rtk.csv"
expect_error "truth time backwards" "rtk.csv: line 20, column 't': time goes backwards" \
  "$plot" run "$tmp/run" --drive "$tmp/bad/drive_back"

mkdir -p "$tmp/bad/drive_late"
awk -F, 'NR <= 2 { print; next } { $1 = $1 + 10000; print }' OFS=, "$tmp/drive/rtk.csv" \
  >"$tmp/bad/drive_late/rtk.csv"
expect_error "truth not overlapping" "no GNSS fix epoch" \
  "$plot" run "$tmp/run" --drive "$tmp/bad/drive_late"

: >"$tmp/file_not_dir"
expect_error "output is a file" "cannot create output folder" \
  "$plot" run "$tmp/run" --drive "$tmp/drive" --out "$tmp/file_not_dir/x"

mkdir -p "$tmp/bad/sweep_empty" "$tmp/bad/sweep_col" "$tmp/bad/sweep_short"
head -n 1 "$tmp/sweep/sweep_average.csv" >"$tmp/bad/sweep_empty/sweep_average.csv"
expect_error "sweep without rows" "sweep_average.csv: no data rows" "$plot" sweep "$tmp/bad/sweep_empty"
sed '1s/,total_s,/,total_time,/' "$tmp/sweep/sweep_average.csv" >"$tmp/bad/sweep_col/sweep_average.csv"
expect_error "sweep missing column" "missing column 'total_s'" "$plot" sweep "$tmp/bad/sweep_col"
sed '4s/,[^,]*$//' "$tmp/sweep/sweep_average.csv" >"$tmp/bad/sweep_short/sweep_average.csv"
expect_error "sweep short row" "sweep_average.csv: line 4: 20 fields, the header has 21" \
  "$plot" sweep "$tmp/bad/sweep_short"
expect_error "sweep folder without csv" "sweep_average.csv: no such file" "$plot" sweep "$tmp/empty_dir"

if [ "$failures" -ne 0 ]; then
  echo "plot_test: $failures failure(s)"
  exit 1
fi
echo "plot_test: all checks passed"
