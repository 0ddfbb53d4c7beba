"""A run from Python against the same run from the command line, and the cost of a Python
callback per recorded row. Interleaved rounds; medians.

    python bench/python/speed.py [--rounds 5] [--engine reference]

Needs the package installed (pip install ./python) and the binary built
(cargo build --release); run from the checkout.
"""

import argparse
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import dem2d

ROOT = Path(__file__).resolve().parents[2]


def timed(action) -> float:
    started = time.perf_counter()
    action()
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--engine", default="reference")
    parser.add_argument("--scene", default="paper-steel")
    args = parser.parse_args()
    binary = ROOT / "target" / "release" / "dem2d"
    scratch = Path(tempfile.mkdtemp())
    scene = dem2d.Scene.named(args.scene)
    cli, python, rows = [], [], 0
    for k in range(args.rounds):
        for folder in ("cli", "python"):
            shutil.rmtree(scratch / folder, ignore_errors=True)
        cli.append(
            timed(
                lambda: subprocess.run(
                    [str(binary), "run", args.scene, "--engine", args.engine, "--quiet",
                     "--out", str(scratch / "cli")],
                    check=True, capture_output=True, cwd=ROOT,
                )
            )
        )
        python.append(timed(lambda: dem2d.run(scene, engine=args.engine, out=scratch / "python")))
        print(f"round {k + 1}: command line {cli[-1]:.2f} s, Python {python[-1]:.2f} s")
    cli_median, python_median = statistics.median(cli), statistics.median(python)
    print(
        f"{args.scene} on {args.engine}, whole run into a folder, packing included, median of "
        f"{args.rounds}: command line {cli_median:.2f} s, Python {python_median:.2f} s, "
        f"ratio {python_median / cli_median:.3f}"
    )

    # A callback at every row of a short run with many rows, against none.
    small = dem2d.Scene.named("small")
    small["run.record_interval"] = 1e-6
    bare, called = [], []
    for _ in range(args.rounds):
        bare.append(timed(lambda: dem2d.run(small, engine=args.engine)))
        seen = []
        called.append(timed(lambda: dem2d.run(small, engine=args.engine, on_row=seen.append)))
        rows = len(seen)
    overhead = (statistics.median(called) - statistics.median(bare)) / rows
    print(
        f"on_row: {rows} rows of small, median {statistics.median(bare):.3f} s without, "
        f"{statistics.median(called):.3f} s with a callback: {overhead * 1e6:.1f} µs per row"
    )
    shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
