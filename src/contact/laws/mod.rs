//! The laws dem2d ships, and a scene's choice of one (`contact.law`).
//!
//! | `contact.law` | law | history | dissipation |
//! |---|---|---|---|
//! | `"danylenko_mykulyak"` (default) | [`danylenko_mykulyak`], the paper's | `δ_m`, `δ_k`, pose (eq. 6) | `E_pl` |
//! | `"thornton_ning"` | [`thornton_ning`], elastic–perfectly-plastic Hertz | `δ_m`, `δ_k` | `E_pl` |
//! | `"walton_braun"` | [`walton_braun`], linear hysteretic | `δ_m`, `δ_k` | `E_pl` |
//! | `"viscoelastic_hertz"` | [`viscoelastic_hertz`], Hertz with Tsuji's dashpot | dashpot force | `E_visc` |
//!
//! The paper's law reads the keys of `[contact]` itself (`p_pl`, `hertz_constant`, `memory`);
//! every other law reads its own table `[contact.NAME]` ([`Keys`]), whose keys all have
//! defaults. A scene may carry the tables of laws it does not choose, so that a sweep over
//! `contact.law` can set each law's constants once; the tangential spring (`shear_stiffness`,
//! `friction`, `walls.friction`) is every law's.
//!
//! Adding a law (docs/design.md §10): its file here with its [`Keys`], one line in the
//! [`laws!`] list below, and its tests.

pub mod danylenko_mykulyak;
pub mod hertz;
pub mod thornton_ning;
pub mod viscoelastic_hertz;
pub mod walton_braun;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use self::danylenko_mykulyak::DanylenkoMykulyak;
use super::law::{NormalLaw, WithLaw};

/// What a law built from a scene may read of its elements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elements {
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio `ν`.
    pub poisson_ratio: f64,
    /// Radius `r` (m).
    pub radius: f64,
    /// Mass `m` (kg).
    pub mass: f64,
}

/// The keys of a law's `[contact.NAME]` table.
pub trait Keys:
    Default + Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned
{
    /// The law they build.
    type Law: NormalLaw;
    /// Checks their ranges: the key (`contact.NAME.KEY`) and what it allows.
    fn check(&self) -> Result<(), (&'static str, String)>;
    /// The law of these constants between `elements`.
    fn law(&self, elements: &Elements) -> Self::Law;
}

/// A key's check: `Err` naming `key`, what it allows and the value found, unless `holds`.
pub(crate) fn require(
    key: &'static str,
    holds: bool,
    allowed: &str,
    value: f64,
) -> Result<(), (&'static str, String)> {
    if holds {
        Ok(())
    } else {
        let found = crate::engine::short(value);
        Err((key, format!("must be {allowed}, found {found}")))
    }
}

/// The laws besides the paper's: each `name: module::Type`, its keys being `module::Keys`.
macro_rules! laws {
    ($($name:ident: $module:ident::$law:ident),* $(,)?) => {
        /// The name of a law, as `contact.law` gives it.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum LawName {
            /// The paper's law (the default).
            #[default]
            DanylenkoMykulyak,
            $(
                #[doc = concat!("[`", stringify!($module), "`].")]
                $name,
            )*
        }

        impl LawName {
            /// Every name, the paper's first.
            pub const ALL: &'static [LawName] = &[LawName::DanylenkoMykulyak, $(LawName::$name,)*];

            /// The name scenes use.
            pub fn name(self) -> &'static str {
                match self {
                    LawName::DanylenkoMykulyak => "danylenko_mykulyak",
                    $(LawName::$name => stringify!($module),)*
                }
            }
        }

        /// The tables `[contact.NAME]` of the laws besides the paper's, as a scene gives them.
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        pub struct Tables {
            $(
                #[doc = concat!("`[contact.", stringify!($module), "]`.")]
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $module: Option<$module::Keys>,
            )*
        }

        impl Tables {
            /// Checks every table given: the key `contact.NAME.KEY` and what it allows.
            pub fn check(&self) -> Result<(), (&'static str, String)> {
                $(
                    if let Some(keys) = &self.$module {
                        Keys::check(keys)?;
                    }
                )*
                Ok(())
            }
        }

        impl Tables {
            /// The table of the law `name` made explicit, its defaults written out where the
            /// scene gave none: what a resolved scene records of the law it ran.
            pub fn with_defaults_of(mut self, name: LawName) -> Self {
                match name {
                    LawName::DanylenkoMykulyak => {}
                    $(
                        LawName::$name => {
                            self.$module.get_or_insert_with(Default::default);
                        }
                    )*
                }
                self
            }

            /// Reads each law's table of `contact` (a scene's `[contact]`) on its own, so that a
            /// key or value it refuses is named in full: `contact.NAME.KEY` and the parser's
            /// message.
            pub fn read_each(contact: &toml::Table) -> Result<(), (String, String)> {
                $(
                    if let Some(table) = contact.get(stringify!($module)) {
                        table
                            .clone()
                            .try_into::<$module::Keys>()
                            .map_err(|e| {
                                let message = e.to_string().replace('\n', " ");
                                let message = message.trim().to_string();
                                let field = message
                                    .rsplit_once("in `")
                                    .and_then(|(_, rest)| rest.split_once('`'))
                                    .map(|(field, _)| field.to_string());
                                let key = match field {
                                    Some(field) => format!("contact.{}.{field}", stringify!($module)),
                                    None => format!("contact.{}", stringify!($module)),
                                };
                                (key, message)
                            })?;
                    }
                )*
                Ok(())
            }
        }

        /// A law dem2d ships, with its constants.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum Builtin {
            /// The paper's law.
            DanylenkoMykulyak(DanylenkoMykulyak),
            $(
                #[doc = concat!("[`", stringify!($module), "`].")]
                $name($module::$law),
            )*
        }

        impl Builtin {
            /// The law `name` selects: the paper's `paper`, or another built from its table in
            /// `tables` (its defaults where the scene gives none) between `elements`.
            pub fn of(
                name: LawName,
                paper: DanylenkoMykulyak,
                tables: &Tables,
                elements: &Elements,
            ) -> Self {
                match name {
                    LawName::DanylenkoMykulyak => Builtin::DanylenkoMykulyak(paper),
                    $(
                        LawName::$name => Builtin::$name(
                            Keys::law(&tables.$module.clone().unwrap_or_default(), elements),
                        ),
                    )*
                }
            }

            /// Hands `work` the compiled law these constants select.
            pub fn select<W: WithLaw>(self, work: W) -> W::Output {
                match self {
                    Builtin::DanylenkoMykulyak(law) => law.select(work),
                    $(Builtin::$name(law) => work.apply(law),)*
                }
            }
        }
    };
}

laws! {
    ThorntonNing: thornton_ning::ThorntonNing,
    WaltonBraun: walton_braun::WaltonBraun,
    ViscoelasticHertz: viscoelastic_hertz::ViscoelasticHertz,
}
