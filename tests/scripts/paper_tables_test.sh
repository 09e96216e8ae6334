#!/usr/bin/env bash
# Test of scripts/paper_tables.py's issue-19 tables on a fixture folder:
# the G1 experiments table (averages, improvement over GNSS, converged
# count per model) and the 25 Hz budget table (the minimum over timing
# repetitions, the slower w per b, margin = 40 ms minus it; a b = w row
# without iterations is left out). A malformed table exits 2 naming it.
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
command -v python3 >/dev/null 2>&1 || { echo "SKIP: no python3"; exit 0; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/paper_tables_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

python3 - "$tmp" <<'PY'
import os, sys
out = sys.argv[1]
head = "drive,source,max_m,acc_m,prec_m,rmse_m,n,converged,iterations\n"
def table(path, sources):
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "table.csv"), "w") as f:
        f.write(head)
        for d in ("d1", "d2"):
            f.write("%s,gnss,20,1,2,2,10,,\n" % d)
            for s, (mx, conv) in sources.items():
                c = conv if d == "d1" else "1"
                f.write("%s,%s,%g,0.5,1,1,10,%s,5\n" % (d, s, mx[d], c))
same = {"d1": 10, "d2": 6}
for car in ("paper", "harsh"):
    for cfg in ("paper", "defaults"):
        base = os.path.join(out, car)
        table(os.path.join(base, "t2-" + cfg),
              {s: (same, "1") for s in ("g1", "g2", "g3")})
        table(os.path.join(base, "t3-" + cfg),
              {s: (same, "") for s in ("g2-online", "g2-final")})
        table(os.path.join(base, "t4-" + cfg),
              {s: (same, "1") for s in ("GO1", "LO1", "GO2", "LO2")})
# One experiment where G1 fails on d1 (Max 30 there).
table(os.path.join(out, "paper", "g1-paper-solver"),
      {"g1": ({"d1": 30, "d2": 6}, "0"), "g2": (same, "1"),
       "g3": (same, "1")})
tcols = ("drive,w_m,b_m,l_m,online_max_m,online_acc_m,online_prec_m,"
         "online_rmse_m,final_max_m,final_acc_m,final_prec_m,final_rmse_m,n,"
         "windows,iterations,total_s,iteration_mean_ms,iteration_p50_ms,"
         "iteration_p99_ms,iteration_max_ms,update_rate_hz,drive_id,"
         "options_id\n")
def timing(run, w, rows):
    p = os.path.join(out, "paper", "timing", run)
    os.makedirs(p, exist_ok=True)
    with open(os.path.join(p, "sweep_average.csv"), "w") as f:
        f.write(tcols)
        for b, it, mean, p99 in rows:
            f.write("average(8),%d,%d,500,1,1,1,1,1,1,1,1,10,2,%d,1,%g,0.4,"
                    "%g,50,%g,,x\n" % (w, b, it, mean, p99,
                                       1e3 / mean if mean else 0))
# The Figures 10-11 sweep: an average row's total_s is the sum over drives.
p = os.path.join(out, "paper", "sweep")
os.makedirs(p)
with open(os.path.join(p, "sweep_average.csv"), "w") as f:
    f.write(tcols)
    f.write("average(8),500,5,500,1,1,1.5,1,1,1,1,1,10,2,100,90,4,0.4,30,50,"
            "250,,x\n")
    # b = w = 500: no iteration (rate 0), left out of the b row's rate.
    f.write("average(8),500,500,500,1,1,9,1,1,1,1,1,10,2,0,5,0,0,0,0,"
            "0,,x\n")
    f.write("average(8),1000,500,500,1,1,8,1,1,1,1,1,10,2,16,6,10,0.4,30,50,"
            "100,,x\n")
timing("r1-w1500", 1500, [(5, 100, 3.0, 30.0), (500, 3, 9.0, 20.0)])
timing("r2-w1500", 1500, [(5, 100, 2.5, 35.0), (500, 3, 11.0, 15.0)])
timing("r1-w2500", 2500, [(5, 100, 4.0, 31.0), (500, 0, 0.0, 0.0)])
timing("r2-w2500", 2500, [(5, 100, 5.0, 33.0), (500, 0, 0.0, 0.0)])
PY

got=$(python3 "$root/scripts/paper_tables.py" "$tmp" 2>&1) || fail "exit $?: $got"
# G1: Max (30 + 6) / 2 = 18 -> 10 % better than GNSS 20; 1 of 2 converged.
echo "$got" | grep -qF "| the paper's solver: both of the above (S) | 18.00 / 0.50 / 1.00 (10.0 / 50.0) 1/2, 1/2 at the minimum | 8.00 / 0.50 / 1.00 (60.0 / 50.0) 2/2, 2/2 at the minimum |" \
  || fail "G1 experiment row: $got"
echo "$got" | grep -qF "| paper preset (configs/paper.flags) | 8.00" \
  || fail "preset row: $got"
echo "$got" | grep -qF "| 5 | 1.50 / 90 | - | 4.00 | 250 | yes |" \
  || fail "sweep row (total over drives as written): $got"
echo "$got" | grep -qF "| 500 | 9.00 / 5 | 8.00 / 6 | 10.00 | 100 | yes |" \
  || fail "sweep row b = w: $got"
# b 5: min over runs 2.5 (w 1500) and 4.0 (w 2500): the slower w is 4.0,
# margin 36.0; p99 min 30.0 and 31.0 -> 31.0, margin 9.0.
echo "$got" | grep -qF "| 5 | 2.50 / 0.40 / 30.0 | 4.00 / 0.40 / 31.0 | 36.0 | 9.0 | yes |" \
  || fail "timing b 5: $got"
# b 500: w 2500 has no iterations (shown as -), w 1500 min 9.0/15.0.
echo "$got" | grep -qF "| 500 | 9.00 / 0.40 / 15.0 | - | 31.0 | 25.0 | yes |" \
  || fail "timing b 500: $got"
echo "$got" | grep -qF "p50 over 8 drive(s) / p99 of the worst drive, each the minimum over 2 single-job runs" || fail "repetitions: $got"

# A malformed experiment table: exit 2, the file named, no traceback.
echo "drive,source,max_m" > "$tmp/paper/g1-paper-solver/table.csv"
echo "d1,g1,x" >> "$tmp/paper/g1-paper-solver/table.csv"
got=$(python3 "$root/scripts/paper_tables.py" "$tmp" 2>&1)
rc=$?
[ "$rc" -eq 2 ] || fail "malformed: exit $rc, want 2: $got"
echo "$got" | grep -q "g1-paper-solver/table.csv:2" || fail "no file:line: $got"
echo "$got" | grep -q Traceback && fail "traceback: $got"
echo "PASS"
