#!/usr/bin/env python3
"""The law sweep's table: each figure's mean ± std over the packings, per law, and each peer
law's change from the paper's law packing by packing (the same packing under both laws).

Usage: python3 bench/laws/paired.py runs/laws-sweep/sweep.csv
"""

import csv
import statistics
import sys

FIGURES = ["peak_pressure", "strain_at_peak", "residual_strain", "W_ext", "E_k", "E_p", "E_pl",
           "E_d", "E_visc", "plastic_pair_fraction"]
PAPER = "danylenko_mykulyak"


def main(path):
    rows = [r for r in csv.DictReader(open(path))]
    stopped = [r for r in rows if r["stop_reason"] != "completed"]
    if stopped:
        sys.exit(f"{path}: {len(stopped)} runs did not complete")
    laws = list(dict.fromkeys(r["contact.law"] for r in rows))
    by = {law: {r["packing.seed"]: r for r in rows if r["contact.law"] == law} for law in laws}
    seeds = sorted(by[PAPER])
    print(f"| figure | {' | '.join(laws)} |")
    print("|---" * (len(laws) + 1) + "|")
    for figure in FIGURES:
        cells = []
        for law in laws:
            values = [float(by[law][s][figure]) for s in seeds]
            spread = statistics.stdev(values) if len(values) > 1 else float("nan")
            cells.append(f"{statistics.mean(values):.4g} ± {spread:.2g}")
        print(f"| `{figure}` | {' | '.join(cells)} |")
    print()
    print(f"Change from the paper's law on the same packing, mean [min, max] over {len(seeds)} "
          "packings; **bold** where every packing moves the same way:")
    print()
    print(f"| figure | {' | '.join(law for law in laws if law != PAPER)} |")
    print("|---" * len(laws) + "|")
    for figure in FIGURES:
        cells = []
        for law in laws:
            if law == PAPER:
                continue
            d = [float(by[law][s][figure]) - float(by[PAPER][s][figure]) for s in seeds]
            cell = f"{statistics.mean(d):+.3g} [{min(d):+.3g}, {max(d):+.3g}]"
            same = all(x > 0 for x in d) or all(x < 0 for x in d)
            cells.append(f"**{cell}**" if same else cell)
        print(f"| `{figure}` | {' | '.join(cells)} |")


if __name__ == "__main__":
    main(sys.argv[1])
