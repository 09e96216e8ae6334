#!/usr/bin/env bash
# scripts/tight-sensitivity (issue 18): its table from a stand-in pgloc whose
# RMSE / Prec follow the perturbed flags by a known rule, the perturbed value
# taken from the run's own config_used.flags, and its bad-input messages.
set -u
script="$1"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/tight_sensitivity_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

mkdir -p "$tmp/datasets/smartloc-berlin-potsdamer-platz"
# The stand-in: RMSE = 4 + 10 * clock_step (+ 1 on RTKLIB, + 2 if
# drift_fraction > 0.0112); Prec = RMSE - 0.5; Max = 20. FLAGS may set
# --pr_clock_step_sigma_m (its value goes to config_used.flags).
cat > "$tmp/pgloc" <<'PY'
#!/usr/bin/env python3
import json, os, sys
a = sys.argv[1:]
out = a[a.index("--out") + 1]
v = {"pr_clock_step_sigma_m": 0.1, "pr_drift_step_sigma_mps": 0.01,
     "drift_fraction": 0.011, "yaw_rate_sigma_radps": 0.002,
     "pr_isb_sigma_m": 50.0}
rtk = False
for i, x in enumerate(a):
    if x == "RTK": rtk = True
    if x == "--fail": sys.exit(2)
    if x.startswith("--") and "=" in x:
        k, val = x[2:].split("=", 1)
        if k in v: v[k] = float(val)
    elif x.startswith("--") and x[2:] in v:
        v[x[2:]] = float(a[i + 1])
rmse = 4 + 10 * v["pr_clock_step_sigma_m"] + (1 if rtk else 0) + \
    (2 if v["drift_fraction"] > 0.0112 else 0)
os.makedirs(out)
json.dump({"fused": {"rmse": rmse, "max": 20.0, "prec": rmse - 0.5}},
          open(out + "/metrics.json", "w"))
with open(out + "/config_used.flags", "w") as f:
    for k, x in v.items(): f.write("--%s=%r\n" % (k, x))
PY
chmod +x "$tmp/pgloc"

out=$(python3 "$script" --pgloc "$tmp/pgloc" --datasets "$tmp/datasets" --detail) ||
  fail "exit $?: $out"
# plain: base 5.0; clock x0.9 4.9, x1.1 5.1; drift_fraction x1.05 -> 7.0;
# the other four 5.0: min 4.9, median 5.0, max 7.0; Prec 0.5 less. Bounds
# 7.97 / 6.05: 7 of 8 meet (Prec 6.50 does not). RTKLIB: 1 more: 5.9 ..
# 8.0, bounds 4.92 / 4.48:
# none.
echo "$out" | grep -q '| defaults | plain | 5.00 / 20.00 / 4.50 | 4.90 / 5.00 / 7.00 | 4.40 / 4.50 / 6.50 | 7 / 8 (< 7.97 / < 6.05) |' ||
  fail "plain row: $out"
echo "$out" | grep -q '| defaults | RTKLIB | 6.00 / 20.00 / 5.50 | 5.90 / 6.00 / 8.00 | 5.40 / 5.50 / 7.50 | 0 / 8 (< 4.92 / < 4.48) |' ||
  fail "RTKLIB row: $out"
echo "$out" | grep -q '| RTKLIB | `--drift_fraction=0.01155` (x 1.05) | 8.00 / 20.00 / 7.50 |' ||
  fail "detail row: $out"
# The perturbed value is FLAGS' own: clock 0.05 -> 0.045 / 0.055.
out=$(python3 "$script" --pgloc "$tmp/pgloc" --datasets "$tmp/datasets" \
      --detail -- --pr_clock_step_sigma_m 0.05) || fail "exit $?: $out"
echo "$out" | grep -q '| plain | `--pr_clock_step_sigma_m=0.045` (x 0.9) | 4.45 / 20.00 / 3.95 |' ||
  fail "perturbation of FLAGS' value: $out"
echo "$out" | grep -q '| --pr_clock_step_sigma_m 0.05 | plain | 4.50 /' ||
  fail "FLAGS as the label: $out"

# Bad input: exit 1 naming the argument; a failed run: exit 2 with its
# command.
err=$(python3 "$script" --pgloc "$tmp/nope" --datasets "$tmp/datasets" 2>&1)
[ $? -eq 1 ] && echo "$err" | grep -q -- "--pgloc $tmp/nope: not an executable" ||
  fail "bad --pgloc: $err"
err=$(python3 "$script" --pgloc "$tmp/pgloc" --datasets "$tmp" 2>&1)
[ $? -eq 1 ] && echo "$err" | grep -q "no smartloc-berlin-potsdamer-platz under $tmp" ||
  fail "bad --datasets: $err"
err=$(python3 "$script" --pgloc "$tmp/pgloc" --datasets "$tmp/datasets" --jobs 0 2>&1)
[ $? -eq 1 ] && echo "$err" | grep -q -- "--jobs must be >= 1" || fail "bad --jobs: $err"
err=$(python3 "$script" --pgloc "$tmp/pgloc" --datasets "$tmp/datasets" -- --fail 2>&1)
[ $? -eq 2 ] && echo "$err" | grep -q "failed (exit 2):.* --fail" ||
  fail "failed run: $err"
echo "PASS"
