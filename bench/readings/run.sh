#!/usr/bin/env bash
# Which reading of the paper's underdetermined constants reproduces its trends (issue 19):
# dem2d sweep over P_pl = inf, 4e9, 3e9, 2e9, 1e9 Pa on every combination of
#   the top:            rough (paper-fig1, the piston on the deposition's top) / flat (paper-flat,
#                       a level top and a lighter piston);
#   the Hertz constant: paper (as printed) / textbook (2√2 × the printed C);
#   Young's modulus:    2e10 Pa (printed) / 2e11 Pa (steel),
# each on SEEDS packings (default 4), then the table of the trends read packing by packing
# (table.py). Usage: bash bench/readings/run.sh [OUT] [SEEDS]   (default OUT: runs/readings)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-runs/readings}
seeds=${2:-4}
cargo build --release --quiet
dem2d=target/release/dem2d
mkdir -p "$out"
for top in rough flat; do
  scene=paper-fig1
  [ "$top" = flat ] && scene=paper-flat
  for constant in paper textbook; do
    for modulus in 2e10 2e11; do
      name="$top-$constant-E$modulus"
      if [ -f "$out/$name/trends.json" ]; then
        echo "kept $name"
        continue
      fi
      echo "sweeping $name"
      "$dem2d" sweep "$scene" --seeds "$seeds" --engine reference --quiet \
        --set "contact.hertz_constant=\"$constant\"" --set "material.youngs_modulus=$modulus" \
        --out "$out/$name"
    done
  done
done
python3 bench/readings/table.py "$out" > "$out/readings.md"
cat "$out/readings.md"
