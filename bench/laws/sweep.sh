#!/usr/bin/env bash
# The paper's law beside the peers' laws on paper-flat (README): four laws, four packings, the
# textbook Hertz constant for all (the peers' elastic curve), the peers' constants matched by
# bench/laws/match.py and kept in experiments/paper-flat.toml. About 90 s of runs on two
# cores. Writes runs/laws-sweep/ and copies its figures to docs/figures/laws-*.svg.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
target/release/dem2d sweep paper-flat --key contact.law \
    --values danylenko_mykulyak,thornton_ning,walton_braun,viscoelastic_hertz --seeds 4 \
    --set contact.hertz_constant=textbook --quiet --out runs/laws-sweep
python3 bench/laws/paired.py runs/laws-sweep/sweep.csv | tee runs/laws-sweep/paired.md
cp runs/laws-sweep/fig1-deformation.svg docs/figures/laws-deformation.svg
cp runs/laws-sweep/fig2-energies.svg docs/figures/laws-energies.svg
