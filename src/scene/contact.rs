//! The `[contact]` table: the law a scene selects (`contact.law`), the paper's constants, the
//! tangential spring, and the tables of the other laws; its unknown keys are refused by name.

use serde::{Deserialize, Deserializer, Serialize};

use super::tables::SettingText;
use super::Material;
use crate::contact::laws::danylenko_mykulyak::DanylenkoMykulyak;
use crate::contact::laws::{LawName, Tables};
use crate::contact::HertzConstant;

/// `[contact]`: the law between elements: which law, the paper's constants, the other laws'
/// tables, and the tangential spring every law shares. (Its unknown keys are refused by
/// [`check_contact_keys`]: serde cannot deny them beside the flattened tables.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Contact {
    /// The normal law (docs/model.md §3, §10–12; [`crate::contact::laws`]).
    pub law: LawName,
    /// Plasticity limit P_pl (Pa) of the paper's law; `inf` (or `"inf"`) is the elastic law.
    #[serde(deserialize_with = "plastic_limit")]
    pub p_pl: f64,
    /// `"paper"` (C as printed, on the half overlap) or `"textbook"` (2√2·C).
    pub hertz_constant: HertzConstant,
    /// Tangential stiffness C_s (N/m).
    pub shear_stiffness: f64,
    /// Friction coefficient C_k between elements; 0 is frictionless (no tangential springs).
    pub friction: f64,
    /// Whether pairs remember their plastic flat across separation (eq. 6).
    pub memory: bool,
    /// `[contact.NAME]`: the constants of the laws besides the paper's.
    #[serde(flatten)]
    pub tables: Tables,
}

/// The keys `[contact]` takes besides the laws' tables.
const CONTACT_KEYS: [&str; 6] = [
    "law",
    "p_pl",
    "hertz_constant",
    "shear_stiffness",
    "friction",
    "memory",
];

/// Refuses a key of `[contact]` that is neither one of [`CONTACT_KEYS`] nor a law's table, and
/// a law's table that does not read.
pub(super) fn check_contact_keys(table: &toml::Table) -> Result<(), (String, String)> {
    let Some(contact) = table.get("contact").and_then(|c| c.as_table()) else {
        return Ok(());
    };
    Tables::read_each(contact)?;
    for key in contact.keys() {
        let known = CONTACT_KEYS.contains(&key.as_str())
            || LawName::ALL
                .iter()
                .any(|n| n.name() == key && *n != LawName::DanylenkoMykulyak);
        if !known {
            let tables: Vec<String> = LawName::ALL[1..]
                .iter()
                .map(|n| format!("[contact.{}]", n.name()))
                .collect();
            return Err((
                format!("contact.{key}"),
                format!(
                    "unknown key; [contact] takes {} and the tables {}",
                    CONTACT_KEYS.join(", "),
                    tables.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

impl Contact {
    /// The paper's law with these constants and elements of `material`.
    pub fn paper_law(&self, material: &Material) -> DanylenkoMykulyak {
        let m = material;
        DanylenkoMykulyak {
            radius: m.radius,
            hertz: self
                .hertz_constant
                .value(m.youngs_modulus, m.poisson_ratio, m.radius),
            plastic_limit: self.p_pl,
            memory: self.memory,
        }
    }
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            law: LawName::DanylenkoMykulyak,
            p_pl: f64::INFINITY,
            hertz_constant: HertzConstant::Paper,
            shear_stiffness: 2.7e6,
            friction: 0.1,
            memory: true,
            tables: Tables::default(),
        }
    }
}

/// `p_pl`: a number, TOML's `inf`, or the string `"inf"`.
fn plastic_limit<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    match SettingText::deserialize(deserializer)? {
        SettingText::Number(v) => Ok(v),
        SettingText::Word(w) if w == "inf" || w == "infinity" => Ok(f64::INFINITY),
        SettingText::Word(w) => Err(serde::de::Error::custom(format!(
            "expected a pressure in Pa or \"inf\", found \"{w}\""
        ))),
    }
}
