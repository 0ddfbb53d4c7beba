//! The summary figures of a deformation diagram P(ε), defined once (docs/design.md §5) and updated
//! every step:
//! `peak_pressure`, the largest pressure of the elements on the piston, and `strain_at_peak`,
//! the strain at that moment; `max_strain`, the largest strain; `residual_strain`, the strain at
//! which P first returns to 0 after the peak (the piston loses contact), or the strain at the
//! end if it never does.

use serde::{Deserialize, Serialize};

/// Running figures of P(ε).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Largest pressure (Pa).
    pub peak_pressure: f64,
    /// Strain at the peak.
    pub strain_at_peak: f64,
    /// Time of the peak (s).
    pub time_at_peak: f64,
    /// Largest strain.
    pub max_strain: f64,
    /// Strain where P first fell back to 0 after the current peak, if it has.
    #[serde(skip)]
    unloaded_at: Option<f64>,
    /// Latest strain.
    #[serde(skip)]
    last_strain: f64,
}

impl Figures {
    /// Takes the state of one step.
    pub fn observe(&mut self, time: f64, strain: f64, pressure: f64) {
        if pressure > self.peak_pressure {
            self.peak_pressure = pressure;
            self.strain_at_peak = strain;
            self.time_at_peak = time;
            self.unloaded_at = None;
        } else if pressure <= 0.0 && self.peak_pressure > 0.0 && self.unloaded_at.is_none() {
            self.unloaded_at = Some(strain);
        }
        self.max_strain = self.max_strain.max(strain);
        self.last_strain = strain;
    }

    /// `residual_strain`: where the unloading branch reached P = 0, else the latest strain.
    pub fn residual_strain(&self) -> f64 {
        self.unloaded_at.unwrap_or(self.last_strain)
    }
}

/// Every field of [`Figures`], for a checkpoint (the summary shows only the public ones).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct SavedFigures([f64; 5], Option<f64>);

impl From<&Figures> for SavedFigures {
    fn from(f: &Figures) -> Self {
        SavedFigures(
            [
                f.peak_pressure,
                f.strain_at_peak,
                f.time_at_peak,
                f.max_strain,
                f.last_strain,
            ],
            f.unloaded_at,
        )
    }
}

impl From<SavedFigures> for Figures {
    fn from(saved: SavedFigures) -> Self {
        let SavedFigures(
            [peak_pressure, strain_at_peak, time_at_peak, max_strain, last_strain],
            unloaded_at,
        ) = saved;
        Figures {
            peak_pressure,
            strain_at_peak,
            time_at_peak,
            max_strain,
            unloaded_at,
            last_strain,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residual_strain_is_where_the_piston_leaves_after_the_peak() {
        let mut figures = Figures::default();
        for (k, (strain, pressure)) in [
            (0.0, 0.0),
            (0.1, 5.0),
            (0.2, 9.0),
            (0.18, 3.0),
            (0.15, 0.0),
            (0.14, 0.0),
        ]
        .into_iter()
        .enumerate()
        {
            figures.observe(k as f64, strain, pressure);
        }
        assert_eq!(figures.peak_pressure, 9.0);
        assert_eq!(figures.strain_at_peak, 0.2);
        assert_eq!(figures.max_strain, 0.2);
        assert_eq!(figures.residual_strain(), 0.15);
    }

    #[test]
    fn without_unloading_the_residual_is_the_last_strain() {
        let mut figures = Figures::default();
        figures.observe(0.0, 0.1, 2.0);
        figures.observe(1.0, 0.3, 1.0);
        assert_eq!(figures.residual_strain(), 0.3);
    }
}
