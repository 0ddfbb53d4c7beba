#!/usr/bin/env python3
"""Re-implementation, in plain Python, of the three peer contact laws exactly as their sources code
them (LIGGGHTS 3.8.0 normal_model_thornton_ning.h and normal_model_hooke_hysteresis.h, LAMMPS
29Sep2021-update2 GRANULAR/pair_granular.cpp), integrated with the peers' own scheme (velocity
Verlet, force evaluated after the drift with the half-step velocity) on the same scene, time step
and initial gap as bench/peers/run.sh. Prints model,speed_m_s,restitution,max_overlap_m and, when
bench/peers/peers.csv exists, the peers' restitution and the relative difference.

It is the executable form of the notes (bench/peers/NOTES.md): if it matches the peers, the notes
describe what the peers do. Standard library only.
"""
import csv
import math
import os
import sys

PI = math.pi
R_PART, RHO, E_YOUNG, NU = 0.01, 7800.0, 2e11, 0.29
M = RHO * 4.0 / 3.0 * PI * R_PART**3
MS = M / 2.0                                   # m*  = m_i m_j / (m_i + m_j)
RS = R_PART / 2.0                              # R*  = r_i r_j / (r_i + r_j)
ES = 1.0 / (2.0 * (1.0 - NU**2) / E_YOUNG)     # E*  = 1/((1-nu_i^2)/E_i + (1-nu_j^2)/E_j)


def hertz_tc(v):
    return 2.87 * (MS**2 / (RS * ES**2 * v)) ** 0.2


# ---------------------------------------------------------------- LIGGGHTS thornton_ning, gamma = 0
class ThorntonNingLiggghts:
    """normal_model_thornton_ning.h with surfaceEnergy = 0 (fc = 0): incremental force."""

    def __init__(self, yield_ratio, r_i=R_PART):
        self.a_y = r_i * yield_ratio          # line 243: a_yield = ri * yield_ratio[itype]
        self.reset()

    def reset(self):                           # surfacesClose: all history zero
        self.virgin = 0
        self.d_old = self.d_max = self.f_old = self.f_max = 0.0
        self.detaching = 0
        self.det_delta = self.det_force = 0.0
        self.yielded = 0

    def force(self, delta, vn):
        E, R = ES, RS
        if self.virgin != 1:                   # lines 266-278 (fc = 0)
            self.f_old, self.d_old, self.virgin = 0.0, 0.0, 1
            self.f_max, self.d_max = 0.0, 0.0
            self.detaching, self.det_delta, self.det_force, self.yielded = 0, 0.0, 0.0, 0
        f_old, d_old = self.f_old, self.d_old
        go = True
        if self.detaching == 1:
            if delta >= self.det_delta:        # reload from the detaching point
                self.detaching = 0
                d_old, f_old = self.det_delta, self.det_force
            else:
                f, go = 0.0, False
        if go:
            dn = delta - d_old
            if delta >= self.d_max:            # loading
                self.d_max = delta
                a = math.sqrt(R * delta)
                if self.yielded == 0 and a >= self.a_y:
                    self.yielded = 1
                if self.yielded:
                    f = f_old + 2.0 * E * self.a_y * dn          # plastic: pi p_y R* = 2 E* a_y
                else:
                    f = f_old + 2.0 * E * math.sqrt(R * delta) * dn
            else:                              # unloading / reloading below delta_max
                # yielded: R_p = R* f_max / (f_max + sqrt(4 fc f_max)) = R* when fc = 0
                f = f_old + 2.0 * E * math.sqrt(R * delta) * dn
            if f < 0.0:                        # gamma_s == 0 && f < 0
                f = 0.0
                self.detaching, self.det_delta, self.det_force = 1, delta, 0.0
        self.f_max = max(self.f_max, f)
        self.d_old, self.f_old = delta, f
        return f


# ---------------------------------------------------------------- LIGGGHTS hooke/hysteresis
def hooke_k1(char_vel):
    sq = math.sqrt(RS)
    return 16.0 / 15.0 * sq * ES * (15.0 * MS * char_vel**2 / (16.0 * sq * ES)) ** 0.2


class HookeHysteresisLiggghts:
    """normal_model_hooke_hysteresis.h; coefficientRestitution e_n -> gamman (0 when e_n = 1)."""

    def __init__(self, char_vel, kn2k2max, kn2kc, phif, e_n=1.0):
        self.kn = hooke_k1(char_vel)
        self.k2max = self.kn * kn2k2max
        self.kc = self.kn * kn2kc
        self.dlim = (self.k2max / (self.k2max - self.kn)) * phif * 2.0 * RS
        lg = math.log(e_n)
        self.gamman = 0.0 if lg == 0.0 else math.sqrt(4.0 * MS * self.kn / (1.0 + (PI / lg) ** 2))
        self.reset()

    def reset(self):
        self.dmax = 0.0

    def force(self, delta, vn):
        kn, k2max, kc, dlim = self.kn, self.k2max, self.kc, self.dlim
        if delta > self.dmax:
            self.dmax = delta
        dmax = self.dmax
        if dmax >= dlim:
            k2 = k2max
            ftmp = k2 * (delta - dlim) + kn * dlim
            if ftmp >= -kc * delta:
                fh = ftmp
            else:
                fh = -kc * delta
                self.dmax = 0.5 * (delta + math.sqrt(delta * delta + 4 * ((kn + kc) * delta * dlim / (k2max - kn))))
        else:
            k2 = kn + (k2max - kn) * dmax / dlim
            ftmp = k2 * (delta - dmax) + kn * dmax
            if ftmp >= kn * delta:
                fh = kn * delta
            elif ftmp > -kc * delta:
                fh = ftmp
            else:
                fh = -kc * delta
                self.dmax = 0.5 * (delta + math.sqrt(delta * delta + 4 * ((kn + kc) * delta * dlim / (k2max - kn))))
        return fh - self.gamman * vn


# ---------------------------------------------------------------- LAMMPS granular hertz/material
def tsuji_alpha(e):
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3
            + 27.467 * e**4 - 18.022 * e**5 + 4.8218 * e**6)


class HertzLammps:
    """pair_granular.cpp hertz/material, damping tsuji | viscoelastic, no limit_damping."""

    def __init__(self, damp, model, limit_damping=False):
        self.k = 4.0 / 3.0 * ES                 # normal_coeffs[0] = 4/3 E*
        self.model = model
        self.limit = limit_damping
        self.eta = tsuji_alpha(damp) if model == "tsuji" else damp

    def reset(self):
        pass

    def force(self, delta, vn):
        a = math.sqrt(RS * delta)
        knfac = self.k * a                      # 4/3 E* sqrt(R* delta)  (secant, F/delta)
        fne = knfac * delta
        if self.model == "tsuji":
            damp = math.sqrt(MS * knfac)
        else:                                   # viscoelastic
            damp = a * MS
        f = fne - self.eta * damp * vn
        if self.limit and f < 0.0:              # limit_damping keyword
            f = 0.0
        return f


# ---------------------------------------------------------------- integration (as LAMMPS/LIGGGHTS)
def collide(law, V, steps=6002):
    """Velocity Verlet in the relative coordinate; returns (e, max overlap)."""
    dt = float("%.6g" % (hertz_tc(V) / 2000.0))
    gap = float("%.6g" % (2.0 * V * dt))
    # gap, dt rounded as run.sh passes them (printf %.6g)
    s = 2.0 * R_PART + gap                      # centre distance
    u = -V                                      # ds/dt
    f = 0.0                                     # no contact at setup
    law.reset()
    touching = False
    dmax = 0.0
    for _ in range(steps):
        u += 0.5 * dt * f / MS
        s += dt * u
        delta = 2.0 * R_PART - s
        if delta > 0.0:
            touching = True
            vn = u                              # v_i - v_j along n_ij: < 0 while approaching
            f = law.force(delta, vn)
            dmax = max(dmax, delta)
        else:
            if touching:
                law.reset()
            touching = False
            f = 0.0
        u += 0.5 * dt * f / MS
    return u / V, dmax


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    speeds = [0.1, 0.3, 1.0, 3.0, 10.0]
    yr = float("%.12g" % (PI * RS * 1e9 / (2 * ES) / R_PART))
    k1 = float("%.12g" % hooke_k1(1.0))

    def phif_for(v, c=3.0):
        return float("%.12g" % ((c - 1) ** 2 * v * math.sqrt(MS / k1) / (2 * c * RS)))

    cases = []
    for v in [0.01] + speeds:
        cases.append(("liggghts_thornton_ning_py1e9", v, ThorntonNingLiggghts(yr)))
    for v in speeds:
        cases.append(("liggghts_hooke_hysteresis_k2k1_2", v, HookeHysteresisLiggghts(1.0, 3.0, 0.0, phif_for(v))))
    for v in speeds:
        cases.append(("liggghts_hooke_hysteresis_fixed", v, HookeHysteresisLiggghts(1.0, 3.0, 0.0, phif_for(1.0))))
    for ein in ("0.5", "0.8", "1.0"):
        for v in speeds:
            cases.append(("lammps_hertz_tsuji_e" + ein, v, HertzLammps(float(ein), "tsuji")))
    for ein in ("0.5", "0.8"):
        for v in speeds:
            cases.append(("lammps_hertz_tsuji_e%s_limit_damping" % ein, v, HertzLammps(float(ein), "tsuji", True)))
    for v in speeds:
        cases.append(("lammps_hertz_viscoelastic_eta3e7", v, HertzLammps(3e7, "viscoelastic")))
    for v in speeds:
        cases.append(("lammps_hertz_elastic", v, HertzLammps(0.0, "viscoelastic")))

    peers = {}
    path = os.path.join(here, "peers.csv")
    if os.path.exists(path):
        with open(path) as fh:
            for row in csv.DictReader(fh):
                peers[(row["model"], float(row["speed_m_s"]))] = float(row["restitution"])
    print("model,speed_m_s,restitution,max_overlap_m,peer_restitution,rel_diff")
    worst = 0.0
    for name, v, law in cases:
        e, dmax = collide(law, v)
        p = peers.get((name, v))
        if p is None:
            print("%s,%g,%.8f,%.6g,," % (name, v, e, dmax))
        else:
            d = (e - p) / p
            worst = max(worst, abs(d))
            print("%s,%g,%.8f,%.6g,%.8f,%.2e" % (name, v, e, dmax, p, d))
    if peers:
        print("worst relative difference to the peers: %.2e" % worst, file=sys.stderr)


if __name__ == "__main__":
    main()
