#!/usr/bin/env python3
"""The peers' laws matched to the paper's law on `paper-flat` read with the textbook Hertz
constant (`contact.hertz_constant = "textbook"`, where every law has the same elastic curve):

* Thornton-Ning yields at the paper's yield force F_pl = (2 pi r P_pl)^3 / C^2 (P_pl = 3e9 Pa);
* Walton-Braun loads along the secant of Hertz's curve to F_pl, k1 = F_pl / x_pl (x_pl = 2 delta_pl,
  the full overlap), and unloads with k2 = k1 / e*^2;
* visco-elastic Hertz's alpha gives the restitution e*;

e* being the paper's law's restitution in a head-on frictionless collision whose elastic peak
force would be 4 F_pl (dem2d collide). Prints the [contact.NAME] tables for the scene file.
Usage, from the repository root: python3 bench/laws/match.py
"""

import json
import math
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEM2D = os.path.join(ROOT, "target", "release", "dem2d")
R, RHO, E, NU, P_PL = 0.01, 7800.0, 2e11, 0.29, 3e9
BASE = ["--set", "material.youngs_modulus=2e11", "--set", 'contact.hertz_constant="textbook"',
        "--set", "contact.friction=0"]


def collide(settings, speed):
    args = [DEM2D, "collide", "--v0", repr(speed)] + BASE
    for setting in settings:
        args += ["--set", setting]
    out = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[0])


def main():
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    mass = RHO * 4.0 / 3.0 * math.pi * R**3
    hertz = 2.0 * math.sqrt(2.0) * math.sqrt(2.0) / 3.0 * E / (1.0 - NU * NU) * math.sqrt(R)
    slope = 2.0 * math.pi * R * P_PL
    yield_force = slope**3 / hertz**2
    yield_approach = (slope / hertz) ** 2
    # Thornton-Ning: F_y = pi^3 p_y^3 R*^2 / (6 E*^2).
    e_star, r_star = E / (2.0 * (1.0 - NU * NU)), R / 2.0
    yield_stress = (6.0 * e_star**2 * yield_force / (math.pi**3 * r_star**2)) ** (1.0 / 3.0)
    loading = yield_force / (2.0 * yield_approach)
    # The speed whose elastic peak would be 4 F_pl: (m/2) V^2 / 2 = (4/5) C delta_m^(5/2).
    peak_approach = (4.0 * yield_force / hertz) ** (2.0 / 3.0)
    speed = math.sqrt(2.0 * 0.8 * hertz * peak_approach**2.5 / (0.5 * mass))
    paper = collide([f"contact.p_pl={P_PL!r}"], speed)
    e = paper["restitution"]
    unloading = loading / e**2
    # alpha by bisection: the restitution falls as alpha grows.
    low, high = 0.0, 2.0
    for _ in range(40):
        alpha = 0.5 * (low + high)
        found = collide(['contact.law="viscoelastic_hertz"',
                         f"contact.viscoelastic_hertz.alpha={alpha!r}"], speed)["restitution"]
        low, high = (alpha, high) if found > e else (low, alpha)
    alpha = 0.5 * (low + high)
    print(f"# paper's law, textbook C = {hertz:.6g} N/m^1.5, P_pl = {P_PL:g} Pa: "
          f"F_pl = {yield_force:.6g} N at delta_pl = {yield_approach:.6g} m")
    print(f"# e* = {e:.6f}: head-on at V = {speed:.6g} m/s (elastic peak 4 F_pl)")
    print("[contact.thornton_ning]")
    print(f"yield_stress = {yield_stress:.6e}   # Pa: yields at F_pl")
    print("[contact.walton_braun]")
    print(f"loading_stiffness = {loading:.6e}     # N/m: Hertz's secant to F_pl")
    print(f"unloading_stiffness = {unloading:.6e}   # N/m: e = e*")
    print("[contact.viscoelastic_hertz]")
    print(f"alpha = {alpha:.6f}   # e = e*")


if __name__ == "__main__":
    main()
