"""The paper's Fig. 1 from Python: P(ε) for each plasticity limit P_pl, from the sweep that
`dem2d sweep paper-fig1` runs (the same code, in parallel), drawn with matplotlib.

    python examples/python/fig1.py                       # paper-fig1, about 20 s on 2 cores
    python examples/python/fig1.py --scene paper-flat-textbook --seeds 2

Writes OUT/fig1.png beside the sweep's own tables and SVG figures.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dem2d  # noqa: E402


def pascals(value: str) -> str:
    """``4e9`` as 4·10⁹ Pa, in matplotlib's mathtext."""
    mantissa, exponent = f"{float(value):.1e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    power = f"10^{{{int(exponent)}}}"
    return f"${power}$ Pa" if mantissa == "1" else f"${mantissa} \\cdot {power}$ Pa"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="paper-fig1", help="a scene with a [sweep] table")
    parser.add_argument("--seeds", type=int, help="packings per value (default: the scene's)")
    parser.add_argument("--out", type=Path, help="the sweep folder (default: runs/python-SCENE)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    out = args.out or Path("runs") / f"python-{args.scene}"

    scene = dem2d.Scene.named(args.scene)
    for setting in args.set:
        key, value = setting.split("=", 1)
        scene[key] = value
    swept = dem2d.sweep(scene, seeds=args.seeds, out=out)
    key = next(iter(swept.table))
    runs = swept.runs()

    figure, axes = plt.subplots(figsize=(9, 6), dpi=150)
    values = list(dict.fromkeys(swept.table[key]))
    for value in values:
        # The packings of one value share their recording times: their mean row by row.
        members = [r for v, r in zip(swept.table[key], runs) if v == value]
        length = min(len(r.timeseries["t"]) for r in members)
        strain = np.mean([r.timeseries["strain_avg"][:length] for r in members], axis=0)
        pressure = np.mean([r.timeseries["pressure_avg"][:length] for r in members], axis=0)
        label = "$P_{pl} \\to \\infty$" if value == "inf" else f"$P_{{pl}}$ = {pascals(value)}"
        if len(members) > 1:
            label += f" (mean of {len(members)})"
        axes.plot(strain, pressure * 1e-6, label=label, linewidth=2)
    axes.set_xlabel("strain ε (trailing mean)")
    axes.set_ylabel("pressure on the piston (MPa, trailing mean)")
    axes.set_title(f"{scene.label}: P(ε), the paper's Fig. 1")
    axes.legend()
    axes.grid(alpha=0.3)
    path = out / "fig1.png"
    figure.savefig(path, bbox_inches="tight")
    print(f"wrote {path}")
    for trend in swept.trends:
        print(f"{trend['trend']}: {'holds' if trend['holds'] else 'does not hold'}")


if __name__ == "__main__":
    main()
