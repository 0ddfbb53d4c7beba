//! The energy ledger (docs/model.md §7, the paper's Fig. 2) and the one table of its columns.
//!
//! `E_k = Σ½mv²`, `E_r = Σ½Iω²`, `E_pis = ½MV²`, `E_p` all stored elastic energy (normal,
//! tangential springs, walls), `E_pl` the plastic dissipation `Σ D(δ_m)` booked as it grows,
//! `E_d` the friction dissipation, `E_visc` the viscous dissipation of a law with a dashpot (a
//! column only under such a law), `E_g = −Σ m g·x − M g_y y_p` the potential of the weight in a
//! scene with gravity (a column only there), and `W_ext = ∫ f(t)·(−V_piston) dt` the work of the
//! drive. The paper's total `E = E_k + E_r + E_p + E_pl + E_d + E_pis` (`+ E_visc`, `+ E_g`)
//! must equal `W_ext` plus the initial energy; the difference is the integration error.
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
    /// Potential energy of the weight of the elements and the piston, in a scene with gravity.
    #[serde(rename = "E_g", default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<f64>,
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
        let viscous = match self.viscous {
            Some(viscous) => paper + viscous,
            None => paper,
        };
        match self.gravity {
            Some(gravity) => viscous + gravity,
            None => viscous,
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

/// The gravitational column, after `E_pis`, in a ledger that has one ([`columns`]).
pub const GRAVITY: Column = Column {
    name: "E_g",
    meaning: "gravitational",
    value: |l| l.gravity.unwrap_or(0.0),
};

/// The columns a ledger has, in the order of `timeseries.csv`: [`COLUMNS`], with [`VISCOUS`]
/// after `E_d` under a dashpot law and [`GRAVITY`] after `E_pis` in a scene with gravity.
pub fn columns(extra: Extra) -> Vec<Column> {
    let mut all = COLUMNS.to_vec();
    if extra.viscous {
        let at = all.iter().position(|c| c.name == "E_d").expect("E_d") + 1;
        all.insert(at, VISCOUS);
    }
    if extra.gravity {
        let at = all.iter().position(|c| c.name == "E_pis").expect("E_pis") + 1;
        all.insert(at, GRAVITY);
    }
    all
}

/// The columns a ledger has beyond [`COLUMNS`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extra {
    /// `E_visc`, under a law with a dashpot.
    pub viscous: bool,
    /// `E_g`, in a scene with gravity.
    pub gravity: bool,
}

impl Extra {
    /// Every column there can be.
    pub const ALL: Extra = Extra {
        viscous: true,
        gravity: true,
    };

    /// The columns `ledger` has.
    pub fn of(ledger: &Ledger) -> Extra {
        Extra {
            viscous: ledger.viscous.is_some(),
            gravity: ledger.gravity.is_some(),
        }
    }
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
            gravity: None,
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
