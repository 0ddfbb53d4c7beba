//! Tangential force: an incremental spring capped by Coulomb friction, eqs. (7)–(9).
//!
//! Slip velocity of i relative to j at the contact point, along `t = (−n_y, n_x)` (eq. 9, our
//! reading, note B): `w_t = (v_i − v_j)·t − (r − δ)(ω_i + ω_j)`. The printed (9) has
//! `ω_i × ω_j`, identically zero in 2D; the lever arm of each element is `r − δ`.
//!
//! Each contact carries a scalar `F_s`, the force on i along `t`, zero at first touch. Per step
//! the trial force is `F* = F_s − C_s·w_t·dt` (eq. 7 integrated over the step). If
//! `|F*| ≤ C_k·F_n` the contact sticks and `F_s = F*`; otherwise it slides and
//! `F_s = sign(F*)·C_k·F_n` (eq. 8; our reading: friction opposes slip, so the cap keeps the
//! sign of the trial force — the printed (8) points along the slip, opposite to (7)).
//! The torque on each of i and j is `τ = −(r − δ)·F_s`, so the pair receives power `F_s·w_t`.
//!
//! Energies (docs/model.md §7): the spring stores `F_s²/(2C_s)`; a step dissipates the
//! tangential work not stored in the spring,
//! `ΔE_d = −½(F_s,old + F_s,new)·w_t·dt − (F_s,new² − F_s,old²)/(2C_s)`. It is exactly 0 while
//! sticking, and non-negative while the cap clips a force that keeps its sign over the step; the
//! spring energy released when `F_n` falls or the contact ends is booked here too.
//!
//! The spring is the same whatever the normal law ([`super::law`]): it reads `F_n` alone.

/// The constants of the tangential spring and its Coulomb caps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangential {
    /// Tangential spring stiffness `C_s` (N/m).
    pub shear_stiffness: f64,
    /// Coulomb friction coefficient `C_k` between elements.
    pub friction: f64,
    /// Coulomb friction coefficient against walls and piston.
    pub wall_friction: f64,
}

impl Tangential {
    /// True when pairs carry a tangential spring (both a stiffness and a friction coefficient).
    pub fn has_friction(&self) -> bool {
        self.friction > 0.0 && self.shear_stiffness > 0.0
    }

    /// True when element–wall contacts carry a tangential spring.
    pub fn has_wall_friction(&self) -> bool {
        self.wall_friction > 0.0 && self.shear_stiffness > 0.0
    }

    /// Energy (J) of a spring carrying `F_s`: `F_s²/(2C_s)`.
    pub fn spring_energy(&self, shear_force: f64) -> f64 {
        if shear_force == 0.0 {
            0.0
        } else {
            shear_force * shear_force / (2.0 * self.shear_stiffness)
        }
    }

    /// Friction dissipation (J) of one step in which the spring went from `old` to `new` under
    /// slip velocity `w_t` over `dt`: the tangential work not stored in the spring.
    pub fn friction_dissipation(&self, old: f64, new: f64, slip_velocity: f64, dt: f64) -> f64 {
        -0.5 * (old + new) * slip_velocity * dt
            - (self.spring_energy(new) - self.spring_energy(old))
    }
}

/// Slip velocity `w_t` (m/s): `relative_velocity·t − lever_arm·spin_sum` (eq. 9, note B).
///
/// For a wall contact pass the element's own velocity and spin (the walls do not move along
/// their tangent).
pub fn slip_velocity(relative_tangential_velocity: f64, lever_arm: f64, spin_sum: f64) -> f64 {
    relative_tangential_velocity - lever_arm * spin_sum
}

/// Slip velocity `w_t` (m/s) between unequal elements (docs/model.md §16): each turns its
/// surface at the contact by its own lever arm `r_k − δ`, so
/// `w_t = relative_velocity·t − (l_i·ω_i + l_j·ω_j)`; for equal arms, [`slip_velocity`].
pub fn unequal_slip_velocity(
    relative_tangential_velocity: f64,
    [lever_i, lever_j]: [f64; 2],
    [spin_i, spin_j]: [f64; 2],
) -> f64 {
    relative_tangential_velocity - (lever_i * spin_i + lever_j * spin_j)
}

/// The tangential force after one step and what the step dissipated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentialResponse {
    /// `F_s` (N), the force on i along `t`.
    pub force: f64,
    /// True when the Coulomb cap clipped the trial force (eq. 8).
    pub sliding: bool,
    /// Friction dissipation of the step (J), see [`friction_dissipation`].
    pub dissipation: f64,
}

/// Advances the spring from `previous` under slip velocity `w_t` over `dt`, capped at
/// `friction·normal_force` (eqs. 7–8).
pub fn tangential_force(
    law: &Tangential,
    friction: f64,
    previous: f64,
    normal_force: f64,
    slip_velocity: f64,
    dt: f64,
) -> TangentialResponse {
    let trial = previous - law.shear_stiffness * slip_velocity * dt;
    let cap = friction * normal_force;
    let (force, sliding) = if trial.abs() <= cap {
        (trial, false)
    } else {
        (cap.copysign(trial), true)
    };
    TangentialResponse {
        force,
        sliding,
        dissipation: law.friction_dissipation(previous, force, slip_velocity, dt),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spring() -> Tangential {
        Tangential {
            shear_stiffness: 2.7e6,
            friction: 0.1,
            wall_friction: 0.0,
        }
    }

    #[test]
    fn sticking_dissipates_nothing() {
        let law = spring();
        let (old, slip, dt) = (3.0, 0.7, 1e-6);
        let new = old - law.shear_stiffness * slip * dt;
        let loss = law.friction_dissipation(old, new, slip, dt);
        assert!(loss.abs() < 1e-15 * law.spring_energy(old), "{loss}");
    }

    #[test]
    fn sticks_below_the_cap_and_slides_above() {
        let law = spring();
        let stick = tangential_force(&law, 0.1, 0.0, 100.0, 1.0, 1e-6);
        assert!(!stick.sliding);
        assert!((stick.force + 2.7).abs() < 1e-12);
        assert_eq!(stick.dissipation.abs(), 0.0);
        let slide = tangential_force(&law, 0.1, 0.0, 10.0, 10.0, 1e-6);
        assert!(slide.sliding);
        assert_eq!(slide.force, -1.0);
        assert!(slide.dissipation > 0.0);
    }

    #[test]
    fn frictionless_contact_releases_its_spring() {
        let law = spring();
        let released = tangential_force(&law, 0.1, 2.0, 0.0, 0.0, 1e-6);
        assert_eq!(released.force, 0.0);
        let stored = 4.0 / (2.0 * law.shear_stiffness);
        assert!((released.dissipation / stored - 1.0).abs() < 1e-12);
    }

    #[test]
    fn steady_slip_loads_the_spring_linearly_then_slides_at_the_coulomb_force() {
        // Under a constant slip w the spring rises by C_s·w·dt a step until it reaches the cap
        // C_k·F_n, after exactly ⌈C_k F_n/(C_s w dt)⌉ steps; from then on each step dissipates
        // the Coulomb work C_k F_n·w·dt, and the work done on the contact is what the spring
        // stores plus what friction dissipated.
        let law = spring();
        let (friction, normal_force, slip, dt) = (0.1, 50.0, 0.37, 1e-6);
        let cap = friction * normal_force;
        let loading_steps = (cap / (law.shear_stiffness * slip * dt)).ceil() as usize;
        let mut force = 0.0;
        let (mut work, mut dissipated) = (0.0, 0.0);
        for step in 1..=loading_steps + 50 {
            let out = tangential_force(&law, friction, force, normal_force, slip, dt);
            work += -0.5 * (force + out.force) * slip * dt;
            dissipated += out.dissipation;
            assert_eq!(out.sliding, step >= loading_steps, "step {step}");
            if step < loading_steps {
                let expected = -(step as f64) * law.shear_stiffness * slip * dt;
                assert!((out.force / expected - 1.0).abs() < 1e-12);
                // Zero but for the round-off of the step's work.
                assert!(out.dissipation.abs() <= 1e-12 * (out.force * slip * dt).abs());
            } else {
                assert_eq!(out.force, -cap);
            }
            if step > loading_steps {
                assert!((out.dissipation / (cap * slip * dt) - 1.0).abs() < 1e-12);
            }
            force = out.force;
        }
        let stored = force * force / (2.0 * law.shear_stiffness);
        assert!(((stored + dissipated) / work - 1.0).abs() < 1e-12);
    }
}
