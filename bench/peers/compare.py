#!/usr/bin/env python3
"""dem2d's peer laws against the peers' own runs (bench/peers/peers.csv, written by run.sh).

For each peer model and speed, the same head-on collision of two steel spheres (r = 0.01 m,
rho = 7800 kg/m3, E = 2e11 Pa, nu = 0.29, frictionless) is run with `dem2d collide` at the
parameters that make the two laws the same law (bench/peers/NOTES.md):

* LIGGGHTS thornton_ning, coefficientYieldRatio = a_y/r for p_y = 1e9 Pa
  -> contact.law = "thornton_ning", yield_stress = 1e9, unloading = "liggghts";
* LIGGGHTS hooke/hysteresis with k2 = 2 k1 at each speed, no dashpot, k1 from
  characteristicVelocity = 1 m/s -> contact.law = "walton_braun", k1, k2 = 2 k1;
* LAMMPS hertz/material ... damping tsuji limit_damping, damp = e_in
  -> contact.law = "viscoelastic_hertz", alpha = LAMMPS 29Sep2021's alpha(e_in) polynomial;
* LAMMPS hertz/material, no damping -> viscoelastic_hertz with alpha = 0.

Prints one row per collision and exits 1 if any restitution differs by more than 1 %.
Usage, from the repository root: bash bench/peers/run.sh && python3 bench/peers/compare.py
"""

import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TOLERANCE = 0.01

R, RHO, E, NU = 0.01, 7800.0, 2e11, 0.29
MASS = RHO * 4.0 / 3.0 * math.pi * R**3
E_STAR = E / (2.0 * (1.0 - NU * NU))
R_STAR = R / 2.0


def hooke_k1(characteristic_velocity):
    """LIGGGHTS hooke's k1 (normal_model_hooke.h): Hertz's largest overlap at v_c, linearised."""
    m_star = MASS / 2.0
    return 16.0 / 15.0 * math.sqrt(R_STAR) * E_STAR * (
        15.0 * m_star * characteristic_velocity**2 / (16.0 * math.sqrt(R_STAR) * E_STAR)
    ) ** 0.2


def lammps_tsuji_alpha(e):
    """LAMMPS 29Sep2021 pair_granular.cpp: alpha(e) as coded (no sqrt 2)."""
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4
            - 18.022 * e**5 + 4.8218 * e**6)


def law_settings(model):
    """The dem2d settings of a peer model, or None for one dem2d does not compare."""
    if model == "liggghts_thornton_ning_py1e9":
        return ['contact.law="thornton_ning"', "contact.thornton_ning.yield_stress=1e9",
                'contact.thornton_ning.unloading="liggghts"']
    if model == "liggghts_hooke_hysteresis_k2k1_2":
        k1 = hooke_k1(1.0)
        return ['contact.law="walton_braun"', f"contact.walton_braun.loading_stiffness={k1!r}",
                f"contact.walton_braun.unloading_stiffness={2.0 * k1!r}"]
    for e_in in ("0.5", "0.8"):
        if model == f"lammps_hertz_tsuji_e{e_in}_limit_damping":
            alpha = lammps_tsuji_alpha(float(e_in))
            return ['contact.law="viscoelastic_hertz"', f"contact.viscoelastic_hertz.alpha={alpha!r}"]
    if model == "lammps_hertz_elastic":
        return ['contact.law="viscoelastic_hertz"', "contact.viscoelastic_hertz.alpha=0"]
    return None


def dem2d_restitution(settings, speed):
    args = [os.path.join(ROOT, "target", "release", "dem2d"), "collide", "--v0", repr(speed),
            "--set", "material.youngs_modulus=2e11", "--set", "material.poisson_ratio=0.29",
            "--set", "material.density=7800", "--set", "material.radius=0.01",
            "--set", "contact.friction=0"]
    for setting in settings:
        args += ["--set", setting]
    out = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[0])["restitution"]


def main():
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    with open(os.path.join(HERE, "peers.csv")) as f:
        rows = list(csv.DictReader(f))
    print("model,speed_m_s,peer,dem2d,relative_difference")
    worst = 0.0
    compared = 0
    for row in rows:
        settings = law_settings(row["model"])
        if settings is None:
            continue
        speed = float(row["speed_m_s"])
        peer = float(row["restitution"])
        ours = dem2d_restitution(settings, speed)
        difference = ours / peer - 1.0
        worst = max(worst, abs(difference))
        compared += 1
        print(f"{row['model']},{row['speed_m_s']},{peer:.6f},{ours:.6f},{difference:+.2e}")
    print(f"# {compared} collisions, largest relative difference {worst:.2e} "
          f"(tolerance {TOLERANCE:g})")
    return 0 if compared > 0 and worst <= TOLERANCE else 1


if __name__ == "__main__":
    sys.exit(main())
