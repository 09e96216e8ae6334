# The paper's eight simulated drives (section 7, Table 1: 30-50 min each, > 180 km),
# simulated in memory from the suite seed, as `pgloc simulate --suite paper
# --seed 1` would write them. docs/scale.md describes the format.
#   pgloc eval --manifest data/paper-suite.yaml --out out/paper
#   pgloc eval --manifest data/paper-suite.yaml --shard 3/4 --out out/paper-3
manifest: 1
drives:
  - name: sim-01-highway-underpass
    sim: {suite: paper, drive: 1, seed: 1, car: harsh}
  - name: sim-02-urban-canyon-rural
    sim: {suite: paper, drive: 2, seed: 1, car: harsh}
  - name: sim-03-highway-underpass
    sim: {suite: paper, drive: 3, seed: 1, car: harsh}
  - name: sim-04-rural-urban
    sim: {suite: paper, drive: 4, seed: 1, car: harsh}
  - name: sim-05-urban-canyon-rural
    sim: {suite: paper, drive: 5, seed: 1, car: harsh}
  - name: sim-06-highway-rural
    sim: {suite: paper, drive: 6, seed: 1, car: harsh}
  - name: sim-07-urban-highway
    sim: {suite: paper, drive: 7, seed: 1, car: harsh}
  - name: sim-08-urban
    sim: {suite: paper, drive: 8, seed: 1, car: harsh}
