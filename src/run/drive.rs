//! The piston: its drive, eq. (10) or a prescribed velocity, and the deformation diagram it
//! measures (docs/model.md §5).
//!
//! The force drive: `f(t) = f_0 sin²(π t / t_max)` for `0 ≤ t ≤ t_max`, 0 after, pushing the
//! piston down. The velocity drive ([`Press`]): the piston goes down at `v(t) = v_0 sin²(π t /
//! t_max)` or `v(t) = v_0` for `0 ≤ t ≤ t_max` and stays where it is after; its descent is the
//! closed-form integral `D(t) = v_0 (t/2 − t_max/(4π) sin(2π t/t_max))`, resp. `v_0 t`.
//! Strain `ε = (h_0 − y_p(t)) / h_0` with `h_0` the top of the packing at t = 0 (the piston's
//! start less `piston.start_gap`) over the floor; pressure on the piston `P = F_elements /
//! (W·2r)` (a slab one element thick), and the applied pressure `f(t)/(W·2r)`, `f` the drive's
//! force.

use std::f64::consts::PI;

use crate::engine::{Load, Stroke};
use crate::scene::Profile;

/// The load of eq. (10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Amplitude `f_0` (N).
    pub amplitude: f64,
    /// Duration `t_max` (s).
    pub duration: f64,
}

impl Drive {
    /// `f(t)` (N), downwards.
    pub fn force(&self, time: f64) -> f64 {
        if (0.0..=self.duration).contains(&time) {
            let s = (std::f64::consts::PI * time / self.duration).sin();
            self.amplitude * s * s
        } else {
            0.0
        }
    }
}

impl Load for Drive {
    fn force(&self, time: f64) -> f64 {
        Drive::force(self, time)
    }
}

/// The velocity drive: the piston pressed down at `v_0` times its profile over `t_max`, then
/// held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Press {
    /// Peak speed `v_0` (m/s, downwards).
    pub speed: f64,
    /// Duration `t_max` (s).
    pub duration: f64,
    /// The profile's shape.
    pub profile: Profile,
}

impl Stroke for Press {
    fn descent(&self, time: f64) -> f64 {
        let (v0, t_max) = (self.speed, self.duration);
        let t = time.clamp(0.0, t_max);
        match self.profile {
            Profile::Sin2 => v0 * (0.5 * t - t_max / (4.0 * PI) * (2.0 * PI * t / t_max).sin()),
            Profile::Constant => v0 * t,
        }
    }

    fn speed(&self, time: f64) -> f64 {
        if !(0.0..=self.duration).contains(&time) {
            return 0.0;
        }
        match self.profile {
            Profile::Sin2 => {
                let s = (PI * time / self.duration).sin();
                self.speed * s * s
            }
            // Stopped at t_max itself: the hold begins there.
            Profile::Constant if time == self.duration => 0.0,
            Profile::Constant => self.speed,
        }
    }

    fn acceleration(&self, time: f64) -> f64 {
        if !(0.0..=self.duration).contains(&time) {
            return 0.0;
        }
        match self.profile {
            Profile::Sin2 => {
                let phase = 2.0 * PI * time / self.duration;
                self.speed * PI / self.duration * phase.sin()
            }
            Profile::Constant => 0.0,
        }
    }
}

/// Strain of the packing: `(h_0 − y_p) / h_0`, with `h_0` the packing's top at t = 0 over the
/// floor at y = 0 (negative while a piston started above it has not come down to it).
pub fn strain(initial_top: f64, piston_y: f64) -> f64 {
    (initial_top - piston_y) / initial_top
}

/// Pressure (Pa) of a force `force` on the piston of a box of width `width` for elements of
/// radius `radius`: `force / (W·2r)`.
pub fn pressure(force: f64, width: f64, radius: f64) -> f64 {
    force / (width * 2.0 * radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drive_peaks_at_half_duration_and_stops() {
        let drive = Drive {
            amplitude: 2e5,
            duration: 2.2e-3,
        };
        assert_eq!(drive.force(0.0), 0.0);
        assert!((drive.force(1.1e-3) / 2e5 - 1.0).abs() < 1e-15);
        assert_eq!(drive.force(3e-3), 0.0);
        assert_eq!(drive.force(-1e-9), 0.0);
    }

    /// The descent is the integral of the speed and the speed that of the acceleration:
    /// Simpson's rule over each profile against the closed forms.
    #[test]
    fn the_press_descent_integrates_its_speed() {
        for profile in [Profile::Sin2, Profile::Constant] {
            let press = Press {
                speed: 3.0,
                duration: 2e-3,
                profile,
            };
            // Simpson's error, h⁴(2π/t_max)⁴/180 of the descent, is 3e-16 at this h.
            let n = 20_000;
            let h = 3e-3 / n as f64;
            let simpson = |f: &dyn Fn(f64) -> f64, to: usize| {
                (0..to / 2)
                    .map(|k| {
                        let t = 2.0 * k as f64 * h;
                        h / 3.0 * (f(t) + 4.0 * f(t + h) + f(t + 2.0 * h))
                    })
                    .sum::<f64>()
            };
            for to in [4000, 10_000, 13_332, 20_000] {
                let t = to as f64 * h;
                let integral = simpson(&|t| press.speed(t), to);
                // The constant profile's stop at t_max falls inside one panel of 2h, whose
                // rule is then off by at most that panel's 2h·v_0; before it, exact.
                let tolerance = match profile {
                    Profile::Sin2 => 1e-12 * press.descent(t),
                    Profile::Constant if t > press.duration => 2.0 * h * press.speed,
                    Profile::Constant => 1e-12 * press.descent(t),
                };
                assert!(
                    (integral - press.descent(t)).abs() < tolerance,
                    "{profile:?} at {t}: {integral} against {}",
                    press.descent(t)
                );
                if profile == Profile::Sin2 {
                    let velocity = simpson(&|t| press.acceleration(t), to);
                    assert!(
                        (velocity - press.speed(t)).abs() < 1e-12 * press.speed,
                        "{t}"
                    );
                }
            }
            assert_eq!(press.descent(3e-3), press.descent(2e-3));
            assert_eq!(press.speed(2.5e-3), 0.0);
        }
        let sin2 = Press {
            speed: 3.0,
            duration: 2e-3,
            profile: Profile::Sin2,
        };
        assert!((sin2.descent(2e-3) - 3.0 * 1e-3).abs() < 1e-18);
    }
}
