//! The piston: its drive, eq. (10), and the deformation diagram it measures (docs/model.md §5).
//!
//! `f(t) = f_0 sin²(π t / t_max)` for `0 ≤ t ≤ t_max`, 0 after, pushing the piston down.
//! Strain `ε = (y_p(0) − y_p(t)) / (y_p(0) − y_bottom)`; pressure on the piston
//! `P = F_elements / (W·2r)` (a slab one element thick), and the applied pressure `f(t)/(W·2r)`.

use crate::engine::Load;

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

/// Strain of the packing: `(y_p(0) − y_p) / (y_p(0) − y_bottom)`, with the bottom at y = 0.
pub fn strain(initial_piston_y: f64, piston_y: f64) -> f64 {
    (initial_piston_y - piston_y) / initial_piston_y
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
}
