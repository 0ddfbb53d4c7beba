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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::law::Equivalent;

    /// Every law, built between elements of `radius` and `mass` of steel.
    fn laws_of(radius: f64, mass: f64) -> Vec<Builtin> {
        let elements = Elements {
            youngs_modulus: 2.0e11,
            poisson_ratio: 0.29,
            radius,
            mass,
        };
        let paper = DanylenkoMykulyak {
            radius,
            hertz: danylenko_mykulyak::HertzConstant::Paper.value(2.0e11, 0.29, radius),
            plastic_limit: 1e9,
            memory: true,
        };
        LawName::ALL
            .iter()
            .map(|&name| Builtin::of(name, paper, &Tables::default(), &elements))
            .collect()
    }

    /// The force and stored energy of `law` along a loading to three approaches and back.
    struct Trace {
        approaches: [f64; 3],
    }

    impl WithLaw for Trace {
        type Output = Vec<f64>;
        fn apply<L: NormalLaw>(self, law: L) -> Vec<f64> {
            let mut history = L::History::default();
            let mut out = Vec::new();
            for approach in self.approaches.into_iter().chain([1e-6]) {
                let normal = law.normal(approach, 0.0, Some(1e-8), &mut history);
                out.push(normal.force);
                out.push(law.stored_energy(approach, &history));
                out.push(law.wall_force(approach));
            }
            out
        }
    }

    /// [`Trace`] of the law taken between two equal elements of `radius` and `mass`.
    struct TraceBetween {
        approaches: [f64; 3],
        equivalent: Equivalent,
    }

    impl WithLaw for TraceBetween {
        type Output = Vec<f64>;
        fn apply<L: NormalLaw>(self, law: L) -> Vec<f64> {
            Trace {
                approaches: self.approaches,
            }
            .apply(law.between(self.equivalent))
        }
    }

    #[test]
    fn every_law_taken_between_two_elements_is_its_law_built_for_them() {
        // The law of 10 mm elements taken between two of 25 mm is the law built at 25 mm, to
        // round-off, on every branch (elastic, plastic, unloading) and against a plane.
        let (small, large) = ((0.01, 0.0327), (0.025, 0.0327 * 15.625));
        let approaches = [2e-6, 2e-5, 1e-5];
        for (built, from) in laws_of(large.0, large.1)
            .into_iter()
            .zip(laws_of(small.0, small.1))
        {
            let expected = built.select(Trace { approaches });
            let equivalent = Equivalent {
                radius: large.0,
                mass: large.1,
            };
            let taken = from.select(TraceBetween {
                approaches,
                equivalent,
            });
            for (a, b) in expected.iter().zip(&taken) {
                assert!(
                    (a - b).abs() <= 1e-13 * a.abs().max(1e-30),
                    "{built:?}: {a} {b}"
                );
            }
        }
    }

    #[test]
    fn the_equivalent_pair_keeps_the_effective_radius_and_the_reduced_mass() {
        use crate::contact::law::Body;
        let (i, j) = (
            Body {
                radius: 0.01,
                mass: 2.0,
            },
            Body {
                radius: 0.03,
                mass: 6.0,
            },
        );
        let e = Equivalent::of_pair(i, j);
        // R* = 0.01·0.03/0.04 = 0.0075 m, m* = 2·6/8 = 1.5 kg: the equal pair has r = 2R*.
        assert!((e.radius - 0.015).abs() < 1e-17 && (e.mass - 3.0).abs() < 1e-15);
    }
}
