# The real drives of ../shared/datasets (its README.md): paths are relative to
# --datasets (default ../shared/datasets), so the same manifest serves any
# checkout that has the data beside it. docs/scale.md describes the format.
#   pgloc eval --manifest data/real.yaml --datasets /work/shared/datasets --out out/real
manifest: 1
drives:
  # Nagoya (PPC): Septentrio SPP fixes, POS LV truth, semi-synthetic 25 Hz CAN.
  - name: ppc-nagoya
    path: ppc-nagoya/pgloc
  # Berlin (smartLoc), fixes from our single-point positioning of the raw
  # pseudoranges: the default pre-processing ...
  - name: smartloc-berlin
    path: smartloc-berlin-potsdamer-platz
  # ... and the RTK-corrected one (*_RTK_Input.txt): a per-drive override.
  - name: smartloc-berlin-rtk
    path: smartloc-berlin-potsdamer-platz
    smartloc_variant: RTK
  # Nagoya again from the raw files beside pgloc/: RTKLIB's .pos for the
  # GNSS and the POS LV reference.csv through a column map (its own names).
  - name: ppc-nagoya-raw
    path: ppc-nagoya/pgloc
    gnss: ppc-nagoya/rover_1Hz_spp.pos
    truth: ppc-nagoya/reference.csv
    truth_columns: "t=GPS TOW (s),lat=Latitude (deg),lon=Longitude (deg)"
