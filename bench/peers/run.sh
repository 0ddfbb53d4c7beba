#!/usr/bin/env bash
# Peer check of dem2d's contact laws: one head-on collision of two equal steel spheres
# (r = 0.01 m, rho = 7800 kg/m3, E = 2e11 Pa, nu = 0.29, no gravity, no friction) per model and
# speed, in LIGGGHTS 3.8 (thornton_ning, hooke/hysteresis) and LAMMPS (granular hertz/material
# with tsuji / viscoelastic damping). Prints the table
#   model,speed_m_s,restitution,max_overlap_m,contact_time_s,dt_s
# to stdout and writes it to bench/peers/peers.csv. restitution = -v_rel_after / v_rel_before,
# read at the end of the run; contact_time = time with a non-zero contact force.
# The time step is 1/2000 of the Hertz contact time tc = 2.87 (m*^2/(R* E*^2 V))^(1/5); each run
# lasts 3 tc plus two steps of initial gap. Set KEEP=DIR to keep the per-step traces
# (step overlap v_rel force) in DIR. Not part of `cargo test`. See /tmp/peers-notes.md or
# bench/peers/NOTES.md for the formulas the peers use.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"

missing=""
command -v liggghts >/dev/null 2>&1 || missing="$missing liggghts"
command -v lmp >/dev/null 2>&1 || missing="$missing lmp"
if [ -n "$missing" ]; then
    echo "bench/peers: missing binaries:$missing" >&2
    echo "install them with: sudo apt-get install liggghts lammps   (Debian bookworm: LIGGGHTS 3.8.0, LAMMPS 29Sep2021 update 2)" >&2
    exit 1
fi

work="${KEEP:-}"
if [ -z "$work" ]; then
    work="$(mktemp -d)"
    trap 'rm -rf "$work"' EXIT
else
    mkdir -p "$work"
fi

SPEEDS="${SPEEDS:-0.1 0.3 1 3 10}"
TN_EXTRA_SPEEDS="${TN_EXTRA_SPEEDS:-0.01}"   # below the yield velocity (0.0234 m/s)

# Material and derived constants (all in SI).
calc() { awk "BEGIN { pi = atan2(0, -1); r = 0.01; rho = 7800; E = 2e11; nu = 0.29;
    m = rho*4/3*pi*r^3; ms = m/2; Rs = r/2; Es = E/(2*(1-nu^2)); $1 }"; }
# p_y = 1e9 Pa: a_y = pi R* p_y / (2 E*), coefficientYieldRatio = a_y / r
YR="$(calc 'printf "%.12g", pi*Rs*1e9/(2*Es)/r')"
# hooke/hysteresis: characteristicVelocity 1 m/s (k1), coefficientMaxElasticStiffness 3
VC=1
KMAX=3
K1="$(calc "vc = $VC; printf \"%.12g\", 16/15*sqrt(Rs)*Es*(15*ms*vc^2/(16*sqrt(Rs)*Es))^0.2")"
# phiF that makes k2/k1 = 2 at deltaMax = V sqrt(m*/k1): phiF = (c-1)^2 deltaMax / (2 c R*)
phif_for() { calc "c = $KMAX; dmax = $1*sqrt(ms/$K1); printf \"%.12g\", (c-1)^2*dmax/(2*c*Rs)"; }
PHIF_FIXED="$(phif_for 1)"

out="$work/table.csv"
echo "model,speed_m_s,restitution,max_overlap_m,contact_time_s,dt_s" > "$out"

# run MODEL V BINARY INPUT extra -var args...
run() {
    local model="$1" V="$2" bin="$3" input="$4"; shift 4
    local dt steps gap trace log
    dt="$(calc "V = $V; tc = 2.87*(ms^2/(Rs*Es^2*V))^0.2; printf \"%.6g\", tc/2000")"
    steps=6002
    gap="$(calc "printf \"%.6g\", 2*$V*$dt")"
    trace="$work/${model}_V${V}.txt"
    log="$work/${model}_V${V}.log"
    if ! "$bin" -in "$here/$input" -log none -nocite -screen "$log" -var V "$V" -var dt "$dt" \
        -var steps "$steps" -var gap "$gap" -var out "$trace" "$@" >/dev/null 2>&1; then
        echo "bench/peers: $bin failed on $model at V = $V; see its screen output:" >&2
        tail -5 "$log" >&2 || true
        exit 1
    fi
    awk -v model="$model" -v V="$V" -v dt="$dt" '
        /^#/ { next }
        { if ($2 > mx) mx = $2; if ($4 != 0) n++; vr = $3; last_f = $4 }
        END {
            if (last_f != 0) printf "bench/peers: %s at V = %s still in contact at the end\n", model, V > "/dev/stderr"
            printf "%s,%s,%.8f,%.6g,%.6g,%s\n", model, V, vr / V, mx, n * dt, dt
        }' "$trace" >> "$out"
}

for V in $TN_EXTRA_SPEEDS $SPEEDS; do
    run liggghts_thornton_ning_py1e9 "$V" liggghts in.liggghts_tn -var yr "$YR"
done
for V in $SPEEDS; do
    run liggghts_hooke_hysteresis_k2k1_2 "$V" liggghts in.liggghts_hyst \
        -var vc "$VC" -var kmax "$KMAX" -var phif "$(phif_for "$V")"
done
for V in $SPEEDS; do
    run liggghts_hooke_hysteresis_fixed "$V" liggghts in.liggghts_hyst \
        -var vc "$VC" -var kmax "$KMAX" -var phif "$PHIF_FIXED"
done
for ein in 0.5 0.8 1.0; do
    for V in $SPEEDS; do
        run "lammps_hertz_tsuji_e$ein" "$V" lmp in.lammps_hertz -var damp "$ein" -var dmodel tsuji -var ld 0
    done
done
for ein in 0.5 0.8; do
    for V in $SPEEDS; do
        run "lammps_hertz_tsuji_e${ein}_limit_damping" "$V" lmp in.lammps_hertz -var damp "$ein" -var dmodel tsuji -var ld 1
    done
done
for V in $SPEEDS; do
    run lammps_hertz_viscoelastic_eta3e7 "$V" lmp in.lammps_hertz -var damp 3e7 -var dmodel viscoelastic -var ld 0
done
for V in $SPEEDS; do
    run lammps_hertz_elastic "$V" lmp in.lammps_hertz -var damp 0 -var dmodel viscoelastic -var ld 0
done

cp "$out" "$here/peers.csv"
cat "$out"
