//! The energy ledger (docs/model.md §7, the paper's Fig. 2) and the one table of its columns.
//!
//! `E_k = Σ½mv²`, `E_r = Σ½Iω²`, `E_pis = ½MV²`, `E_p` all stored elastic energy (normal,
//! tangential springs, walls), `E_pl` the plastic dissipation `Σ D(δ_m)` booked as it grows,
//! `E_d` the friction dissipation, `E_visc` the viscous dissipation of a law with a dashpot (a
//! column only under such a law), and `W_ext = ∫ f(t)·(−V_piston) dt`. The paper's total
//! `E = E_k + E_r + E_p + E_pl + E_d + E_pis` (`+ E_visc`) must equal `W_ext` plus the initial
//! energy; the difference is the integration error.
//!
//! [`COLUMNS`] names every figure once: `timeseries.csv`, `summary.json`, `compare.json` and
//! the energy plot all take their names from it.

use serde::{Deserialize, Serialize};

/// One reading of every energy (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Ledger {
    /// Translational kinetic energy of the elements.
    #[serde(rename = "E_k")]
    pub kinetic: f64,
    /// Rotational kinetic energy of the elements.
    #[serde(rename = "E_r")]
    pub rotational: f64,
    /// Stored elastic energy: normal, tangential springs and walls.
    #[serde(rename = "E_p")]
    pub potential: f64,
    /// Plastic dissipation.
    #[serde(rename = "E_pl")]
    pub plastic: f64,
    /// Friction dissipation.
    #[serde(rename = "E_d")]
    pub friction: f64,
    /// Viscous dissipation, under a law that books one ([`crate::contact::law::Account`]).
    #[serde(rename = "E_visc", default, skip_serializing_if = "Option::is_none")]
    pub viscous: Option<f64>,
    /// Kinetic energy of the piston.
    #[serde(rename = "E_pis")]
    pub piston: f64,
    /// Work of the piston drive.
    #[serde(rename = "W_ext")]
    pub external_work: f64,
}

impl Ledger {
    /// The paper's total `E = E_k + E_r + E_p + E_pl + E_d + E_pis`.
    pub fn total(&self) -> f64 {
        let paper = self.kinetic
            + self.rotational
            + self.potential
            + self.plastic
            + self.friction
            + self.piston;
        match self.viscous {
            Some(viscous) => paper + viscous,
            None => paper,
        }
    }

    /// The energy not accounted for: `initial + W_ext − E`.
    pub fn imbalance(&self, initial: f64) -> f64 {
        initial + self.external_work - self.total()
    }
}

/// One column of the ledger as every output names it.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    /// The name in `timeseries.csv`, `summary.json` and `compare.json`.
    pub name: &'static str,
    /// What it is, for the legend of a figure.
    pub meaning: &'static str,
    /// Its value in a reading.
    pub value: fn(&Ledger) -> f64,
}

/// The ledger's columns in the order of `timeseries.csv`.
pub const COLUMNS: [Column; 8] = [
    Column {
        name: "E_k",
        meaning: "kinetic",
        value: |l| l.kinetic,
    },
    Column {
        name: "E_r",
        meaning: "rotational",
        value: |l| l.rotational,
    },
    Column {
        name: "E_p",
        meaning: "potential",
        value: |l| l.potential,
    },
    Column {
        name: "E_pl",
        meaning: "plastic",
        value: |l| l.plastic,
    },
    Column {
        name: "E_d",
        meaning: "friction",
        value: |l| l.friction,
    },
    Column {
        name: "E_pis",
        meaning: "piston",
        value: |l| l.piston,
    },
    Column {
        name: "E_total",
        meaning: "total",
        value: Ledger::total,
    },
    Column {
        name: "W_ext",
        meaning: "work of the drive",
        value: |l| l.external_work,
    },
];

/// The viscous column, after `E_d`, in a ledger that has one ([`columns`]).
pub const VISCOUS: Column = Column {
    name: "E_visc",
    meaning: "viscous",
    value: |l| l.viscous.unwrap_or(0.0),
};

/// The columns of a ledger with (`viscous`) or without a viscous account, in the order of
/// `timeseries.csv`: [`COLUMNS`] with [`VISCOUS`] after `E_d`.
pub fn columns(viscous: bool) -> Vec<Column> {
    let mut all = COLUMNS.to_vec();
    if viscous {
        let at = all.iter().position(|c| c.name == "E_d").expect("E_d") + 1;
        all.insert(at, VISCOUS);
    }
    all
}

/// The energies the force pass books as they happen (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Accounts {
    /// Plastic dissipation `Σ D(δ_m)`.
    pub plastic: f64,
    /// Friction dissipation, released springs included.
    pub friction: f64,
    /// Viscous dissipation of a dashpot law.
    pub viscous: f64,
    /// Work of the drive.
    pub external_work: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_name_the_fields_as_the_summary_serializes_them() {
        let ledger = Ledger {
            kinetic: 1.0,
            rotational: 2.0,
            potential: 3.0,
            plastic: 4.0,
            friction: 5.0,
            viscous: None,
            piston: 6.0,
            external_work: 7.0,
        };
        let json = serde_json::to_value(ledger).unwrap();
        for column in COLUMNS.iter().filter(|c| c.name != "E_total") {
            assert_eq!(
                json[column.name],
                (column.value)(&ledger),
                "{}",
                column.name
            );
        }
        assert_eq!((COLUMNS[6].value)(&ledger), 21.0);
    }
}
