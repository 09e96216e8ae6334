# shellcheck shell=bash
# Shared by scripts/test-parallel and scripts/test-slurm (sourced): the small
# batch they fan out, the unsharded reference and the equality checks.
# Needs $PGLOC (the binary) and $WORK (a fresh folder).

# A manifest of four short simulated drives (deterministic, no data
# needed; ~5 min of driving each) in $WORK/batch.yaml.
scale_manifest() {
  {
    echo "manifest: 1"
    echo "drives:"
    for k in 1 3 6 8; do
      echo "  - name: short-$k"
      echo "    sim: {suite: short, drive: $k, seed: 1}"
    done
  } > "$WORK/batch.yaml"
}

# The sweep grid of the check: 2 w x 2 b = 4 configurations per drive.
export SWEEP_W="${SWEEP_W:-1000,1500}" SWEEP_B="${SWEEP_B:-40,100}"

# The same sweep and eval unsharded, timed.
scale_reference() {
  local t0=$SECONDS
  "$PGLOC" sweep --jobs 2 --w "$SWEEP_W" --b "$SWEEP_B" \
    --out "$WORK/ref-sweep" --manifest "$WORK/batch.yaml" > "$WORK/ref-sweep.log" 2>&1 \
    || { echo "reference sweep failed:"; cat "$WORK/ref-sweep.log"; return 1; }
  "$PGLOC" eval --out "$WORK/ref-eval" --manifest "$WORK/batch.yaml" \
    > "$WORK/ref-eval.log" 2>&1 \
    || { echo "reference eval failed:"; cat "$WORK/ref-eval.log"; return 1; }
  echo "unsharded sweep + eval: $((SECONDS - t0)) s"
}

# sweep.csv without its timing columns (total_s .. update_rate_hz: 16-21).
untimed() { cut -d, -f1-15,22- "$1"; }

# Compares the merged sweep and eval in $1 (sweep) and $2 (eval) with the
# unsharded ones; prints the verdict, returns 1 on a difference.
scale_compare() {
  local sweep="$1" eval="$2" ok=0 rows
  rows=$(($(wc -l < "$WORK/ref-sweep/sweep.csv") - 1))
  if diff <(untimed "$WORK/ref-sweep/sweep.csv") <(untimed "$sweep/sweep.csv") \
      > "$WORK/sweep.diff"; then
    echo "equality: sweep.csv merged == unsharded ($rows rows, timing columns aside): OK"
  else
    echo "equality: sweep.csv merged != unsharded: FAIL"; head -20 "$WORK/sweep.diff"; ok=1
  fi
  if diff <(untimed "$WORK/ref-sweep/sweep_average.csv") \
          <(untimed "$sweep/sweep_average.csv") > "$WORK/avg.diff"; then
    echo "equality: sweep_average.csv merged == unsharded: OK"
  else
    echo "equality: sweep_average.csv merged != unsharded: FAIL"; head "$WORK/avg.diff"; ok=1
  fi
  for f in table.csv table.md; do
    if cmp -s "$WORK/ref-eval/$f" "$eval/$f"; then
      echo "equality: eval $f merged == unsharded ($(grep -c '^short-[0-9]*,gnss,' "$eval/table.csv") drives, byte for byte): OK"
    else
      echo "equality: eval $f merged != unsharded: FAIL"
      diff "$WORK/ref-eval/$f" "$eval/$f" | head -20; ok=1
    fi
  done
  return $ok
}
