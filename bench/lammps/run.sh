#!/usr/bin/env bash
# LAMMPS and dem2d on the same packing and law, one after another, ROUNDS times: prints the
# particle-steps per second of each and the ratios to LAMMPS on one rank (medians of the rounds).
# dem2d runs on THREADS threads (default 1, to compare one core with one rank).
# Needs `lmp` (Debian: apt-get install lammps); without it, says so and exits 0. Not part of
# `cargo test`.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v lmp >/dev/null 2>&1; then
    echo "bench/lammps: lmp not found (apt-get install lammps); skipped"
    exit 0
fi
rounds=${ROUNDS:-3}
steps=${STEPS:-5000}
threads=${THREADS:-1}
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$here/../.." && cargo build --release --quiet)
dem2d="$here/../../target/release/dem2d"
"$dem2d" packing paper-steel --out "$work/packing.csv" 2>/dev/null
# The data file: id type diameter density x y z.
awk -F, -v r=0.01 'NR > 1 { n++; x[n] = $1; y[n] = $2; if ($2 > top) top = $2 }
    END {
        print "dem2d paper-steel packing\n"; print n " atoms"; print "1 atom types\n"
        print "0.0 2.0 xlo xhi"; print "0.0 " top + 0.5 " ylo yhi"; print "-0.01 0.01 zlo zhi\n"
        print "Atoms # sphere\n"
        for (i = 1; i <= n; i++) printf "%d 1 %.17g 7800 %.17g %.17g 0\n", i, 2 * r, x[i], y[i]
    }' "$work/packing.csv" > "$work/data.piston"
dem2d_bench() {
    "$dem2d" bench --engine "$1" --steps "$steps" --threads "$threads" --set 'packing.kind="file"' \
        --set "packing.file=\"$work/packing.csv\"" --set piston.f0=0 \
        --set 'contact.hertz_constant="textbook"' |
        sed -n 's/.*"particle_steps_per_second": \([0-9.e+-]*\).*/\1/p'
}
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
: > "$work/lammps"; : > "$work/reference"; : > "$work/rapier"
for round in $(seq "$rounds"); do
    (cd "$work" && lmp -in "$here/in.piston" -var data "$work/data.piston" -var steps "$steps" \
        -log "$work/log.lammps" -screen none)
    seconds=$(sed -n 's/^Loop time of \([0-9.e+-]*\) on 1 procs.*/\1/p' "$work/log.lammps")
    awk -v s="$seconds" -v n=10500 -v k="$steps" 'BEGIN { printf "%.6g\n", n * k / s }' >> "$work/lammps"
    dem2d_bench reference >> "$work/reference"
    dem2d_bench rapier >> "$work/rapier"
    echo "round $round: lammps $(tail -1 "$work/lammps"), reference $(tail -1 "$work/reference"), rapier $(tail -1 "$work/rapier") particle-steps/s"
done
lammps=$(median < "$work/lammps")
for code in lammps reference rapier; do
    rate=$(median < "$work/$code")
    awk -v c="$code" -v r="$rate" -v l="$lammps" 'BEGIN { printf "%-10s %.3g particle-steps/s  %.2f x LAMMPS\n", c, r, r / l }'
done
