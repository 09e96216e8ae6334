#!/usr/bin/env python3
"""Prints the README tables of scripts/paper-tables from its output folder.

Usage: paper_tables.py OUT   (OUT as written by scripts/paper-tables)

Reads OUT/<car>/<table>/table.csv (pgloc eval) and OUT/paper/sweep/
sweep_average.csv (pgloc sweep) and prints Markdown with the paper's own
figures (Das et al. 2021, Tables 2-4, Figures 10-11) beside ours. Exit 2 when
a table is missing or malformed, naming the file.
"""
import csv
import os
import sys

# The paper's averages over its 8 drives: Max, Acc, Prec (m), improvement of
# Max and Prec w.r.t. GNSS (%), converged drives (None = not stated).
PAPER = {
    "gnss": (23.53, 0.72, 1.63, None, None, None),
    "t2": {
        "G1": (18.39, 0.72, 1.74, 21.84, -6.75, "3/8"),
        "G2": (7.17, 0.71, 1.34, 69.53, 17.79, "8/8"),
        "G3": (11.89, 0.71, 1.38, 49.47, 15.34, None),
    },
    "t3": {"online": (9.29, 0.71, 1.35, 60.53, 16.81, None)},
    "t4": {
        "GO1": (7.17, 0.71, 1.34, 69.53, 17.79, None),
        "LO1": (9.29, 0.71, 1.35, 60.52, 17.18, None),
        "GO2": (8.12, 0.70, 1.29, 65.49, 20.86, None),
        "LO2": (8.13, 0.70, 1.30, 65.45, 20.25, None),
    },
}
CONFIGS = [("paper", "t{}-paper", "paper car, paper preset"),
           ("paper", "t{}-defaults", "paper car, defaults"),
           ("harsh", "t{}-paper", "harsh car, paper preset"),
           ("harsh", "t{}-defaults", "harsh car, defaults")]


def fail(msg):
    print("paper_tables: " + msg, file=sys.stderr)
    sys.exit(2)


def read_table(path):
    """{source: {drive: row}} of a pgloc eval table.csv."""
    if not os.path.isfile(path):
        fail(path + ": missing (run scripts/paper-tables)")
    out = {}
    with open(path, newline="") as f:
        for line, row in enumerate(csv.DictReader(f), start=2):
            if row.get("drive") in ("average", "improvement_percent"):
                continue  # pgloc's own summary rows; averaged here again
            try:
                r = {k: float(row[k]) for k in ("max_m", "acc_m", "prec_m")}
                r["converged"] = row.get("converged", "")
            except (KeyError, ValueError) as e:
                fail("%s:%d: bad row (%s)" % (path, line, e))
            out.setdefault(row["source"], {})[row["drive"]] = r
    return out


def average(rows):
    n = len(rows)
    avg = [sum(r[k] for r in rows.values()) / n
           for k in ("max_m", "acc_m", "prec_m")]
    conv = sum(1 for r in rows.values() if r["converged"] == "1")
    return avg, conv, n


def cell(avg, gnss, conv=None, n=None):
    imp_max = 100.0 * (gnss[0] - avg[0]) / gnss[0]
    imp_prec = 100.0 * (gnss[2] - avg[2]) / gnss[2]
    s = "%.2f / %.2f / %.2f (%.1f / %.1f)" % (avg[0], avg[1], avg[2],
                                              imp_max, imp_prec)
    if conv is not None:
        s += " %d/%d" % (conv, n)
    return s


def paper_cell(p):
    s = "%.2f / %.2f / %.2f" % p[:3]
    if p[3] is not None:
        s += " (%.1f / %.1f)" % (p[3], p[4])
    if p[5]:
        s += " " + p[5]
    return s


def comparison(out, number, rows, title):
    """rows: [(label, source in table.csv, paper key or None)]."""
    print("\n" + title + "\n")
    print("| Max / Acc / Prec m (improvement Max / Prec %) | the paper | " +
          " | ".join(c[2] for c in CONFIGS) + " |")
    print("| --- " * (2 + len(CONFIGS)) + "|")
    tables = [read_table(os.path.join(out, car, name.format(number),
                                      "table.csv"))
              for car, name, _ in CONFIGS]
    gnss = [average(t["gnss"])[0] for t in tables]
    print("| GNSS | " + paper_cell(PAPER["gnss"]) + " | " +
          " | ".join("%.2f / %.2f / %.2f" % tuple(g) for g in gnss) + " |")
    for label, source, key in rows:
        p = PAPER["t%d" % number].get(key) if key else None
        cells = []
        for t, g in zip(tables, gnss):
            if source not in t:
                cells.append("-")
                continue
            avg, conv, n = average(t[source])
            global_run = not source.endswith(("-online", "-final")) and \
                source not in ("LO1", "LO2")
            cells.append(cell(avg, g, conv, n) if global_run
                         else cell(avg, g))
        print("| %s | %s | %s |" % (label, paper_cell(p) if p else "",
                                    " | ".join(cells)))


def per_drive(out):
    t = read_table(os.path.join(out, "paper", "t2-paper", "table.csv"))
    print("\nPer drive, paper car, paper preset (global): Max / Acc / Prec m"
          " (converged)\n")
    print("| drive | GNSS | G1 | G2 | G3 |")
    print("| --- | --- | --- | --- | --- |")
    for drive in sorted(t["gnss"]):
        cells = []
        for s in ("gnss", "g1", "g2", "g3"):
            r = t[s][drive]
            c = "%.2f / %.2f / %.2f" % (r["max_m"], r["acc_m"], r["prec_m"])
            if s != "gnss" and r["converged"] != "1":
                c += " (not converged)"
            cells.append(c)
        print("| %s | %s |" % (drive, " | ".join(cells)))


def sweep(out):
    path = os.path.join(out, "paper", "sweep", "sweep_average.csv")
    if not os.path.isfile(path):
        print("\n(sweep not run: " + path + " missing)")
        return
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["drive"].startswith("average")]
    ws = sorted({float(r["w_m"]) for r in rows})
    bs = sorted({float(r["b_m"]) for r in rows})
    by = {(float(r["w_m"]), float(r["b_m"])): r for r in rows}
    print("\nFigures 10-11 analog, paper car, paper preset: online Prec m / "
          "total time s of the 8 drives, per (w, b); then the slowest mean "
          "time of one Gauss-Newton iteration over w and the lowest update "
          "rate. The paper: Prec best at b 5, similar for b 5-66, worse "
          "beyond; time falls with b; every b within the 25 Hz budget "
          "(mean iteration < 40 ms)\n")
    print("| b m | " + " | ".join("w %d" % w for w in ws) +
          " | iteration mean ms | update rate Hz | within 25 Hz |")
    print("| --- " * (len(ws) + 4) + "|")
    for b in bs:
        cells, mean_ms, rate = [], 0.0, float("inf")
        for w in ws:
            r = by.get((w, b))
            if r is None:
                cells.append("-")
                continue
            # total_s of an average row is already the sum over drives.
            cells.append("%.2f / %.0f" % (float(r["online_prec_m"]),
                                         float(r["total_s"])))
            if float(r["iteration_mean_ms"]) > 0:  # b = w: no iteration
                mean_ms = max(mean_ms, float(r["iteration_mean_ms"]))
                rate = min(rate, float(r["update_rate_hz"]))
        print("| %g | %s | %.2f | %.0f | %s |" % (
            b, " | ".join(cells), mean_ms, rate,
            "yes" if mean_ms < 40.0 else "no"))


# Issue 19: why G1 converges on 3/8 drives in the paper and on 8/8 here.
# (table name under OUT/paper, label); each row switches one choice of the
# paper preset (configs/paper.flags), or of "the paper's solver" (one start,
# undamped Gauss-Newton), on the paper car. scripts/paper-tables runs them.
G1_EXPERIMENTS = [
    ("t2-paper", "paper preset (configs/paper.flags)"),
    ("g1-single-start", "one start (--multi_start=false)"),
    ("g1-undamped", "undamped Gauss-Newton (--gn_damping=false)"),
    ("g1-paper-solver", "the paper's solver: both of the above (S)"),
    ("g1-reading", "G2's GNSS nodes start at the fix (--gnss_node_start=reading)"),
    ("g1-S-reading", "S + GNSS nodes at the fix"),
    ("g1-heading", "heading row on GNSS edges, 200 /rad^2 "
                   "(--gnss_heading_information=200)"),
    ("g1-S-heading", "S + heading row 200 /rad^2"),
    ("g1-S-heading-1e4", "S + heading row 1e4 /rad^2"),
    ("g1-S-it10", "S + 10 iterations at most (--max_iterations=10)"),
    ("g1-S-odometry-heading", "S + start heading of the odometry frame "
                              "(--init_heading=odometry)"),
    ("g1-S-odometry-heading-reading", "S + odometry-frame heading + GNSS "
                                      "nodes at the fix"),
    ("g1-lm-odometry-heading", "one start, Levenberg-Marquardt "
                               "(--solver=lm), odometry-frame heading"),
    ("g1-lm-odometry-heading-reading", "the same + GNSS nodes at the fix"),
]


def g1_experiments(out):
    rows = [(n, l) for n, l in G1_EXPERIMENTS
            if os.path.isfile(os.path.join(out, "paper", n, "table.csv"))]
    if not rows:
        print("\n(G1 experiments not run)")
        return
    print("\nG1 / G2 / G3 convergence, one switch at a time (paper car, "
          "global): Max / Acc / Prec m (improvement Max / Prec %), drives "
          "converged (a tolerance met) and drives at the minimum (Max "
          "within 0.5 m of the preset's G2); the paper: G1 18.39 / 0.72 / 1.74 (21.8 / -6.8) 3/8, "
          "G2 7.17 / 0.71 / 1.34 (69.5 / 17.8) 8/8\n")
    print("| paper preset with ... | G1 | G2 | G3 |")
    print("| --- | --- | --- | --- |")
    # "at the minimum": the drive's Max within 0.5 m of the preset's G2, the
    # minimum every model reaches from a good start. A solver can meet its
    # tolerance at a local minimum hundreds of metres off.
    ref = read_table(os.path.join(out, "paper", "t2-paper", "table.csv"))
    for name, label in rows:
        t = read_table(os.path.join(out, "paper", name, "table.csv"))
        g = average(t["gnss"])[0]
        cells = []
        for s in ("g1", "g2", "g3"):
            if s not in t:
                cells.append("-")
                continue
            avg, conv, n = average(t[s])
            at = sum(1 for d, r in t[s].items()
                     if d in ref.get("g2", {}) and
                     abs(r["max_m"] - ref["g2"][d]["max_m"]) <= 0.5)
            cells.append(cell(avg, g, conv, n) + ", %d/%d at the minimum" %
                         (at, n))
        print("| %s | %s |" % (label, " | ".join(cells)))


BUDGET_MS = 40.0  # one CAN sample at 25 Hz (section 7.3.3)


def timing(out):
    """Min over repeated single-job sweeps of each (w, b)'s mean and p99
    iteration time, the slowest w per b, against the 40 ms budget."""
    base = os.path.join(out, "paper", "timing")
    runs = sorted(os.listdir(base)) if os.path.isdir(base) else []
    best = {}  # (w, b) -> [mean ms, p50 ms, p99 ms, repetitions]
    drives = set()
    for run in runs:
        path = os.path.join(base, run, "sweep_average.csv")
        if not os.path.isfile(path):
            continue
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if not r["drive"].startswith("average") or \
                        float(r["iterations"]) == 0:
                    continue  # b = w: no batch inside a window
                drives.add(r["drive"][len("average"):].strip("()"))
                k = (float(r["w_m"]), float(r["b_m"]))
                v = [float(r["iteration_mean_ms"]),
                     float(r["iteration_p50_ms"]),
                     float(r["iteration_p99_ms"])]
                if k in best:
                    b = best[k]
                    best[k] = [min(b[0], v[0]), min(b[1], v[1]),
                               min(b[2], v[2]), b[3] + 1]
                else:
                    best[k] = v + [1]
    if not best:
        print("\n(timing not run: %s missing)" % base)
        return
    ws = sorted({k[0] for k in best})
    bs = sorted({k[1] for k in best})
    reps = min(v[3] for v in best.values())
    print("\n25 Hz budget, paper car, paper preset: the time of one update "
          "(one Gauss-Newton iteration) per batch, ms, mean / p50 over %s "
          "drive(s) / p99 of the worst drive, each the minimum over %d "
          "single-job runs; margins = 40 ms (one CAN sample at 25 Hz) minus "
          "the slower w's mean and p99\n" % ("/".join(sorted(drives)), reps))
    print("| b m | " + " | ".join("w %d mean / p50 / p99" % w for w in ws) +
          " | margin mean ms | margin p99 ms | mean within 25 Hz |")
    print("| --- " * (len(ws) + 4) + "|")
    for b in bs:
        cells, mean_ms, p99_ms = [], 0.0, 0.0
        for w in ws:
            v = best.get((w, b))
            if v is None:
                cells.append("-")
                continue
            cells.append("%.2f / %.2f / %.1f" % (v[0], v[1], v[2]))
            mean_ms, p99_ms = max(mean_ms, v[0]), max(p99_ms, v[2])
        print("| %g | %s | %.1f | %.1f | %s |" % (
            b, " | ".join(cells), BUDGET_MS - mean_ms, BUDGET_MS - p99_ms,
            "yes" if mean_ms < BUDGET_MS else "no"))


def main():
    if len(sys.argv) != 2:
        fail("usage: paper_tables.py OUT")
    out = sys.argv[1]
    comparison(out, 2, [("G1", "g1", "G1"), ("G2", "g2", "G2"),
                        ("G3", "g3", "G3")],
               "Table 2 analog: global, G1 / G2 / G3 (averages of 8 drives; "
               "converged drives after the cell)")
    per_drive(out)
    comparison(out, 3, [("online (w 1000, b 5)", "g2-online", "online"),
                        ("window-final", "g2-final", None)],
               "Table 3 analog: hopping window w 1000 m / b 5 m, l 500 m, G2")
    comparison(out, 4, [("GO1", "GO1", "GO1"), ("LO1", "LO1", "LO1"),
                        ("GO2", "GO2", "GO2"), ("LO2", "LO2", "LO2")],
               "Table 4 analog: w 1500 m / b 40 m, G2 (GO/LO = global/online; "
               "1 = CAN, 2 = stereo VO + CAN)")
    sweep(out)
    g1_experiments(out)
    timing(out)


if __name__ == "__main__":
    main()
