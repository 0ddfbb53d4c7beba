"""Fixtures: the dem2d command line built from this checkout, to compare the package with."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `dem2d` binary of this checkout (`cargo build --release`), or DEM2D_BIN."""
    binary = Path(os.environ.get("DEM2D_BIN", ROOT / "target" / "release" / "dem2d"))
    if not binary.is_file():
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    return binary


def run_cli(cli: Path, *args: str) -> subprocess.CompletedProcess:
    """Runs the command line from the checkout, as a user would."""
    return subprocess.run([str(cli), *args], cwd=ROOT, capture_output=True, text=True)
