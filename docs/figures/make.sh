#!/usr/bin/env bash
# Regenerates the figures of the README's "Reproducing the paper" from the commands it shows.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
dem2d=target/release/dem2d
$dem2d sweep paper-fig1 --engine reference --quiet --out runs/paper-fig1-sweep
$dem2d run paper-fig3 --engine reference --quiet --out runs/paper-fig3 > /dev/null
$dem2d sweep paper-flat --engine reference --quiet --out runs/paper-flat-sweep
$dem2d run paper-steel --engine reference --quiet --out runs/paper-steel > /dev/null
$dem2d run paper-flat --engine reference --quiet --out runs/paper-flat > /dev/null
$dem2d sweep paper-flat --engine reference --key piston.t_max --values 2.2e-3,2.2e-2 --seeds 1 \
    --set 'piston.drive="velocity"' --set piston.stroke=0.0105 --set run.t_end=2.4e-2 \
    --quiet --out runs/paper-flat-rates
$dem2d sweep chain-impact --engine reference --quiet --out runs/chain-impact-sweep
$dem2d packing small --set packing.count=2000 --set packing.width=0.8 \
    --out runs/packing-mono.csv --svg docs/figures/packing-mono.svg > /dev/null
$dem2d packing small --set packing.count=2000 --set packing.width=0.8 \
    --set 'packing.radius_distribution.uniform=[0.008,0.012]' \
    --out runs/packing-poly.csv --svg docs/figures/packing-poly.svg > /dev/null
cp runs/paper-fig1-sweep/fig1-deformation.svg runs/paper-fig1-sweep/fig2-energies.svg docs/figures/
cp runs/paper-fig1-sweep/trends.md docs/figures/paper-fig1-trends.md
cp runs/paper-fig3/forces.svg docs/figures/fig3-forces.svg
cp runs/paper-fig3/pair-*.svg docs/figures/fig3-pair.svg
cp runs/paper-flat-sweep/fig1-deformation.svg docs/figures/flat-fig1-deformation.svg
cp runs/paper-flat-sweep/fig2-energies.svg docs/figures/flat-fig2-energies.svg
cp runs/paper-flat-sweep/trends.md docs/figures/paper-flat-trends.md
cp runs/paper-steel/deformation.svg docs/figures/rough-deformation.svg
cp runs/paper-flat/deformation.svg docs/figures/flat-deformation.svg
cp runs/paper-flat-rates/fig1-deformation.svg docs/figures/rates-deformation.svg
cp runs/chain-impact-sweep/wave-peaks.svg docs/figures/chain-wave-peaks.svg
