#!/usr/bin/env bash
# LAMMPS and dem2d on the same packing and law, one after another, ROUNDS times (default 5):
# LAMMPS on 1 and 2 MPI ranks, dem2d's two engines on 1 and 2 threads. Prints the particle-steps
# per second of each (medians of the rounds), the speed-up of the second core for each code,
# and dem2d against LAMMPS on as many cores. Needs `lmp` (Debian: apt-get install lammps) and,
# for the second rank, `mpirun`; without `lmp`, says so and exits 0. Not part of `cargo test`.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v lmp >/dev/null 2>&1; then
    echo "bench/lammps: lmp not found (apt-get install lammps); skipped"
    exit 0
fi
rounds=${ROUNDS:-5}
steps=${STEPS:-5000}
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
    "$dem2d" bench --engine "$1" --steps "$steps" --threads "$2" --set 'packing.kind="file"' \
        --set "packing.file=\"$work/packing.csv\"" --set piston.f0=0 \
        --set 'contact.hertz_constant="textbook"' |
        sed -n 's/.*"particle_steps_per_second": \([0-9.e+-]*\).*/\1/p'
}
# LAMMPS on $1 ranks: particle-steps per second from its loop time.
lammps_bench() {
    local launch=()
    if [ "$1" -gt 1 ]; then
        launch=(mpirun -np "$1")
        [ "$(id -u)" = 0 ] && launch+=(--allow-run-as-root)
    fi
    (cd "$work" && "${launch[@]}" lmp -in "$here/in.piston" -var data "$work/data.piston" \
        -var steps "$steps" -log "$work/log.lammps" -screen none)
    seconds=$(sed -n "s/^Loop time of \([0-9.e+-]*\) on $1 procs.*/\1/p" "$work/log.lammps")
    awk -v s="$seconds" -v n=10500 -v k="$steps" 'BEGIN { printf "%.6g\n", n * k / s }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
codes="lammps-1 lammps-2 reference-1 reference-2 rapier-1 rapier-2"
for code in $codes; do : > "$work/$code"; done
for round in $(seq "$rounds"); do
    line="round $round:"
    for code in $codes; do
        name=${code%-*} cores=${code##*-}
        case $name in
            lammps) lammps_bench "$cores" >> "$work/$code" ;;
            *) dem2d_bench "$name" "$cores" >> "$work/$code" ;;
        esac
        line="$line $code $(tail -1 "$work/$code")"
    done
    echo "$line particle-steps/s"
done
for code in $codes; do median < "$work/$code" > "$work/$code.median"; done
rate() { cat "$work/$1.median"; }
echo "medians of $rounds rounds, particle-steps/s (cores: ranks for LAMMPS, threads for dem2d):"
for name in lammps reference rapier; do
    awk -v c="$name" -v one="$(rate "$name-1")" -v two="$(rate "$name-2")" \
        -v l1="$(rate lammps-1)" -v l2="$(rate lammps-2)" 'BEGIN {
            printf "%-10s 1 core %.3g, 2 cores %.3g: %.2f x from the second core; %.2f x LAMMPS on 1, %.2f x LAMMPS on 2\n",
                c, one, two, two / one, one / l1, two / l2 }'
done
