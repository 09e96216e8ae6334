#!/usr/bin/env bash
# The five flags of issue 18's second attempt (--pr_online_rounds,
# --pr_lock_los_share, --pr_lock_check_s, --pr_output_lag_s,
# --pr_persist_odds; TightOptions in lib/solve/tight_coupling.h): `run --help`
# shows each one's range, a value just outside it exits 1 with a message
# naming the flag and that range before any work, and the range's ends are
# accepted (the run goes on to the data, exit 2 for a folder that is none).
set -u
pgloc="$1"
# $tmp, fail and expect RC PATTERN ARGS...
. "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

"$pgloc" run --help >"$tmp/help" 2>&1 || fail "run --help: exit $?"
# flag, default in help, range as help and the error print it, a value
# below and above it, the two ends.
while IFS="|" read -r flag default range unit below above lo hi; do
  [ "$unit" = "-" ] && unit="" || unit=" $unit"
  # The flag's help entry, its wrapped lines joined.
  entry=$(awk -v f="--$flag=" '
    index($1, f) == 1 { on = 1; printf "%s", $0; next }
    on && /^      / && $1 !~ /^--/ { printf " %s", $0; next }
    { on = 0 }' "$tmp/help" | tr -s ' ')
  [[ "$entry" == " --$flag=$default "*"[$range$unit]" ]] ||
    fail "run --help: no '--$flag=$default ... [$range$unit]' in '$entry'"
  for bad in "$below" "$above"; do
    expect 1 "^pgloc: error: --$flag=$bad is out of range: valid $range$unit$" \
      run --gnss pseudorange --mode hopping --$flag="$bad" --data /nonexistent
  done
  for good in "$lo" "$hi"; do
    expect 2 "/nonexistent" \
      run --gnss pseudorange --mode hopping --$flag="$good" --data /nonexistent
  done
done <<'EOF'
pr_online_rounds|1|1 .. 20|-|0|21|1|20
pr_lock_los_share|0|0 .. 1|-|-0.01|1.01|0|1
pr_lock_check_s|2|0 .. 3600|s|-1|3601|0|3600
pr_lost_check_s|20|0 .. 3600|s|-1|3601|0|3600
pr_lost_chi2|9.21|1 .. 10000|-|0.5|10001|1|10000
pr_output_lag_s|0|0 .. 3600|s|-0.5|3600.5|0|3600
pr_persist_odds|1|1 .. 1000000|-|0.99|2000000|1|1e6
pr_vbi_iterations|100|1 .. 1000|-|0|1001|1|1000
pr_vbi_min_change|1e-05|0 .. 1|-|-0.1|1.5|0|1
pr_vbi_max_components|10|1 .. 32|-|0|33|1|32
pr_fold_chi2|9|0.1 .. 10000|-|0.09|10001|0.1|10000
pr_fold_weight|0|0 .. 1|-|-0.01|1.01|0|1
pr_fold_scale|1|0.001 .. 1000|-|9e-04|1001|0.001|1000
EOF
echo "tight flags: ranges in help and enforced"
