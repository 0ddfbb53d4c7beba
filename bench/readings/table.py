"""The readings table: for each reading swept by run.sh, each of the paper's five trends as
P_pl falls, read packing by packing (trends.json's `paired`: the mean difference, last P_pl
minus first, the stated way with p < 0.05 by the paired t-test; "hardly changes": within a
tenth of the first value).

Usage: python3 bench/readings/table.py runs/readings > runs/readings/readings.md
"""

import json
import pathlib
import sys

SHORT = {
    "the residual strain grows": "residual strain grows",
    "the maximum of P(ε) shifts to larger strain": "peak shifts right",
    "E_pl grows and E_d falls": "E_pl up, E_d down",
    "E_k hardly changes": "E_k steady",
    "the total energy grows": "W_ext grows",
}


def cell(trend):
    """One trend: its verdict packing by packing, and each figure's packings and p."""
    parts = []
    for figure in trend["figures"]:
        paired = figure["paired"]
        if paired is None:
            parts.append(f"`{figure['figure']}`: one packing")
            continue
        change = figure["relative_change"]
        shown = "from 0" if change is None else f"{100 * change:+.0f} %"
        parts.append(
            f"{paired['in_direction']}/{paired['packings']}, p = {paired['p_value']:.1g}, {shown}"
        )
    verdict = {True: "**holds**", False: "no", None: "?"}[trend["holds_paired"]]
    return verdict + " (" + "; ".join(parts) + ")"


def main(folder):
    rows = []
    for path in sorted(pathlib.Path(folder).glob("*/trends.json")):
        trends = json.loads(path.read_text())
        held = sum(1 for t in trends if t["holds_paired"])
        rows.append((path.parent.name, trends, held))
    if not rows:
        sys.exit(f"no trends.json under {folder}")
    names = [SHORT[t["trend"]] for t in rows[0][1]]
    print("| reading (top, C, E) | " + " | ".join(names) + " | trends held |")
    print("|---" * (len(names) + 2) + "|")
    for name, trends, held in rows:
        print(f"| {name} | " + " | ".join(cell(t) for t in trends) + f" | {held} of 5 |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/readings")
