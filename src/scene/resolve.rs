//! A scene made ready to run: its packing generated and checked, and every `"auto"` replaced by
//! the value it stands for, so that what runs is what the resolved `scene.toml` says.
//!
//! * `piston.mass = "auto"`: one row of elements across the box, `floor(W/2r)·m`;
//! * `run.dt = "auto"`: the automatic step under the stability estimate, resolving the drive's
//!   pulse ([`crate::engine::timestep`], docs/model.md §6); a given `run.dt` above the estimate,
//!   or giving the pulse fewer than 20 steps, is refused;
//! * `run.record_interval = "auto"`: `t_end/1000`;
//! * `run.pressure_window = "auto"`: `t_max/20`;
//! * `material.thickness = "auto"` of a disc: one diameter;
//! * the table `[contact.NAME]` of the law `contact.law` names, with its defaults.

use std::path::Path;
use std::sync::Arc;

use super::packing::{generate, top_of, Motion, Packed, Radii};
use super::settle::{self, Settled};
use super::{DriveKind, InputError, PairSelection, Profile, Scene, Setting, Shape};
use crate::engine::{short, timestep, Choice, Contacts, Inertia, Law, Placement, Settings, Sizes};

/// The most steps a run may take: more is a scene whose time step is degenerate.
pub const MAX_STEPS: f64 = 1e10;
/// The most rows a time series may have.
pub const MAX_ROWS: f64 = 1e7;

/// Refuses a time step that is not a positive number or that makes `run.t_end` take more than
/// [`MAX_STEPS`] steps, naming the key to change.
/// Refuses a step that would make the run take more than [`MAX_STEPS`] steps, naming `run.dt`
/// and, when the step is automatic, `limiting`: what sets it, with its keys.
fn check_step_count(
    origin: &str,
    scene: &Scene,
    dt: f64,
    limiting: &'static str,
) -> Result<(), InputError> {
    let steps = scene.run.t_end / dt;
    if dt > 0.0 && dt.is_finite() && steps <= MAX_STEPS {
        return Ok(());
    }
    let why = match scene.run.dt {
        Setting::Value(_) => format!(
            "{dt:e} s makes run.t_end = {:e} s take {steps:.3e} steps; at most {MAX_STEPS:e}",
            scene.run.t_end
        ),
        Setting::Auto => format!(
            "the automatic step is {dt:.3e} s ({steps:.3e} steps for run.t_end = {:e} s; at most \
             {MAX_STEPS:e}): the stability estimate is set by {limiting} and is degenerate",
            scene.run.t_end
        ),
    };
    Err(InputError::new(origin, "run.dt", why))
}

/// The most kinetic energy (J) an impact of the scene's motion can press into one contact
/// (docs/model.md §6): two of the packing file's fastest elements head-on, `m·v² + I·ω²`, and
/// the piston's, `½M·V²` of its launch with what the drive and its weight add over the gap,
/// `(f_0 + M|g_y|)·gap`, or, under the velocity drive, `½M·v_0²` of the press's peak speed.
/// 0 in the paper's experiment.
fn impact_energy(scene: &Scene, inertia: &Inertia, piston_mass: f64, motion: &[Motion]) -> f64 {
    let fastest = motion.iter().fold(0.0f64, |most, m| {
        let [vx, vy] = m.velocity;
        most.max(vx * vx + vy * vy)
    });
    let spin = motion
        .iter()
        .fold(0.0f64, |most, m| most.max(m.spin * m.spin));
    let elements = inertia.mass * fastest + inertia.moment * spin;
    let p = &scene.piston;
    let piston = match p.drive {
        DriveKind::Velocity => 0.5 * piston_mass * p.speed.unwrap_or(0.0).powi(2),
        DriveKind::Force => {
            let weight = scene.gravity.map_or(0.0, |[_, gy]| piston_mass * gy.abs());
            0.5 * piston_mass * p.velocity * p.velocity + (p.f0 + weight) * p.start_gap
        }
    };
    elements + piston
}

/// Every element's radius, mass and moment of a packing of radii `radii` (none for a packing of
/// one size), of the scene's material.
fn sizes_of(scene: &Scene, radii: &[f64]) -> Option<Arc<Sizes>> {
    if radii.is_empty() {
        return None;
    }
    let inertia: Vec<Inertia> = radii.iter().map(|&r| scene.inertia_of(r)).collect();
    Some(Arc::new(Sizes {
        radius: radii.to_vec(),
        mass: inertia.iter().map(|i| i.mass).collect(),
        moment: inertia.iter().map(|i| i.moment).collect(),
    }))
}

/// A scene with concrete values and its initial packing.
#[derive(Clone, Debug)]
pub struct Resolved {
    /// The scene with every `auto` replaced by the value used (and a packing file's path made
    /// absolute); its TOML reruns the same run.
    pub scene: Scene,
    /// Initial centres (m).
    pub centres: Vec<[f64; 2]>,
    /// Each element's initial velocity and spin from the packing file; empty: all at rest (and
    /// always after a resume, whose state is the checkpoint's).
    pub motion: Vec<Motion>,
    /// Each element's radius (m) in a polydisperse packing; empty: every element has
    /// `material.radius`.
    pub radii: Vec<f64>,
    /// What the settling phase came to, when the scene has one and this resolution ran it.
    pub settled: Option<Settled>,
    /// The settled packing's contacts, which the run starts from.
    pub settled_contacts: Option<Arc<Contacts>>,
    /// The scene's file, for messages.
    pub origin: String,
    /// Time step (s).
    pub dt: f64,
    /// Why the time step is what it is.
    pub dt_reason: String,
    /// Whether the step is the automatic one (`run.dt = "auto"`), which `run.accuracy` sets.
    pub dt_automatic: bool,
    /// Time between recorded rows (s).
    pub record_interval: f64,
    /// Window of the averaged pressure and strain (s).
    pub pressure_window: f64,
    /// Piston mass M (kg).
    pub piston_mass: f64,
    /// A law given in code ([`Resolved::with_law`]) instead of the one `contact.law` names.
    custom_law: Option<Law>,
}

impl Resolved {
    /// Checks the scene, generates the packing and resolves the automatic values; checks the
    /// time step. `scene_file` names the scene in errors and resolves a relative packing file.
    pub fn new(scene: &Scene, scene_file: &Path) -> Result<Self, InputError> {
        scene.validate(&scene_file.display().to_string())?;
        let packed = generate(scene, scene_file)?;
        Self::resolve(scene, scene_file, packed, None, true)
    }

    /// [`Resolved::new`] with the packing's centres given, not generated or read: a resumed run
    /// takes them from its checkpoint, and needs neither the deposition nor the packing file.
    pub fn with_centres(
        scene: &Scene,
        scene_file: &Path,
        centres: Vec<[f64; 2]>,
        radii: Vec<f64>,
    ) -> Result<Self, InputError> {
        let packed = Packed {
            centres,
            motion: Vec::new(),
            radii,
        };
        Self::resolve(scene, scene_file, packed, None, false)
    }

    /// [`Resolved::in_memory`] under a law given in code, of any type implementing
    /// [`crate::contact::law::NormalLaw`] ([`Law::new`]), instead of the one `contact.law`
    /// names: the automatic step takes its stiffness. `examples/custom_law.rs` runs one. A
    /// checkpoint of such a run resumes only from code, with the same law.
    pub fn with_law(scene: &Scene, law: Law) -> Result<Self, InputError> {
        let origin = Path::new("(in memory)");
        scene.validate(&origin.display().to_string())?;
        let packed = generate(scene, origin)?;
        Self::resolve(scene, origin, packed, Some(law), true)
    }

    /// Resolves `scene` on the packing `packed`, under `custom_law` if one is given, and
    /// settles the packing first (`[settle]`) when `settling`: not for centres a checkpoint
    /// gives, which are settled already.
    fn resolve(
        scene: &Scene,
        scene_file: &Path,
        packed: Packed,
        custom_law: Option<Law>,
        settling: bool,
    ) -> Result<Self, InputError> {
        let Packed {
            centres,
            motion,
            radii,
        } = packed;
        let origin = scene_file.display().to_string();
        scene.validate(&origin)?;
        if let PairSelection::Listed(pairs) = &scene.record.pairs {
            for (k, &[i, j]) in pairs.iter().enumerate() {
                let key = (i.min(j), i.max(j));
                if pairs[..k].iter().any(|&[a, b]| (a.min(b), a.max(b)) == key) {
                    return Err(InputError::new(
                        origin,
                        "record.pairs",
                        format!("[{i}, {j}] is listed twice; list each pair once"),
                    ));
                }
                if i == j || i.max(j) as usize >= centres.len() {
                    return Err(InputError::new(
                        origin,
                        "record.pairs",
                        format!(
                            "[{i}, {j}] is not a pair of two of the {} elements (indices 0 to {})",
                            centres.len(),
                            centres.len().saturating_sub(1)
                        ),
                    ));
                }
            }
        }
        let mut scene = scene.clone();
        if let Some(file) = &scene.packing.file {
            // The resolved scene lives in the run folder: its packing file must not move with it.
            let dir = scene_file.parent().unwrap_or(Path::new("."));
            let absolute = std::path::absolute(dir.join(file)).unwrap_or_else(|_| dir.join(file));
            scene.packing.file = Some(absolute);
        }
        // The law's constants as run, defaults included.
        scene.contact.tables = scene
            .contact
            .tables
            .clone()
            .with_defaults_of(scene.contact.law);
        if scene.material.shape == Shape::Disc && scene.material.thickness == Setting::Auto {
            scene.material.thickness = Setting::Value(2.0 * scene.material.radius);
        }
        if let (Some(stroke), None) = (scene.piston.stroke, scene.piston.speed) {
            let p = &mut scene.piston;
            p.speed = Some(match p.profile.unwrap_or_default() {
                Profile::Sin2 => 2.0 * stroke / p.t_max,
                Profile::Constant => stroke / p.t_max,
            });
            p.stroke = None;
        }
        let inertia = scene.inertia();
        let sizes = sizes_of(&scene, &radii);
        if custom_law.is_some() && sizes.is_some() {
            return Err(InputError::new(
                origin,
                "packing.radius_distribution",
                "a law given in code is built for elements of one size: use \"mono\" and a \
                 packing of material.radius"
                    .to_string(),
            ));
        }
        let law = custom_law
            .clone()
            .unwrap_or_else(|| scene.contact_law_of(sizes.clone()));
        let (centres, settled, settled_contacts) = match (&scene.settle, settling) {
            (Some(_), true) if !motion.is_empty() => {
                return Err(InputError::new(
                    origin,
                    "settle",
                    "a settle starts the packing at rest and ends it at rest: it cannot keep the \
                     packing file's vx, vy, omega; drop those columns or the [settle] table"
                        .to_string(),
                ));
            }
            (Some(settle), true) => {
                let radii = Radii {
                    radius: scene.material.radius,
                    radii: &radii,
                };
                let (centres, contacts, report) =
                    settle::settle(&scene, settle, &origin, &law, inertia, &centres, radii)?;
                (centres, Some(report), Some(Arc::new(contacts)))
            }
            _ => (centres, None, None),
        };
        let per_row = (scene.packing.width / (2.0 * law.radius()))
            .floor()
            .max(1.0);
        let piston_mass = scene.piston.mass.or(per_row * inertia.mass);
        scene.piston.mass = Setting::Value(piston_mass);
        // The largest contact force the step is made for: the load, the impact of the initial
        // motion, and the weight of everything in a scene with gravity.
        let elements_mass = match &sizes {
            Some(sizes) => sizes.mass.iter().sum(),
            None => centres.len() as f64 * inertia.mass,
        };
        let weight = scene
            .gravity
            .map_or(0.0, |[gx, gy]| (elements_mass + piston_mass) * gx.hypot(gy));
        // An impact of the heaviest element bounds that of any.
        let heaviest = sizes.as_ref().map_or(inertia, |sizes| sizes.heaviest());
        let impact = impact_energy(&scene, &heaviest, piston_mass, &motion);
        let load = scene.piston.f0 + timestep::impact_force(&law, impact) + weight;
        // The piston's contacts: a row across the box, of the smallest elements of a
        // polydisperse packing (more contacts share the load, each stiffer for its share).
        let contacts = match &sizes {
            Some(sizes) => (scene.packing.width / (2.0 * sizes.radius_range().0))
                .floor()
                .max(1.0),
            None => per_row,
        };
        let piston = timestep::Piston {
            mass: piston_mass,
            contacts,
        };
        let limit =
            timestep::stability_limit(&law, &inertia, load).min(piston.stability_limit(&law, load));
        let (dt, dt_reason) = match scene.run.dt {
            Setting::Auto => timestep::automatic(
                limit,
                scene.run.t_end,
                scene.piston.t_max,
                scene.run.accuracy,
            ),
            Setting::Value(dt) if dt > limit => {
                return Err(InputError::new(
                    origin,
                    "run.dt",
                    format!(
                        "{dt:e} s is above the stability estimate {limit:e} s of velocity Verlet \
                         for this scene (2/ω_max at the contact force {load} N of piston.f0, \
                         the impact of the initial motion and the weight); use at most that, or \
                         \"auto\""
                    ),
                ));
            }
            Setting::Value(dt) if dt > scene.piston.t_max / timestep::MIN_PULSE_STEPS => {
                return Err(InputError::new(
                    origin,
                    "run.dt",
                    format!(
                        "{dt:e} s gives the pulse piston.t_max = {:e} s {} steps; it needs at \
                         least {} (\"auto\" gives it 200)",
                        scene.piston.t_max,
                        short(scene.piston.t_max / dt),
                        timestep::MIN_PULSE_STEPS
                    ),
                ));
            }
            Setting::Value(dt) => (
                dt,
                format!("given (run.dt), under the stability estimate {limit:e} s"),
            ),
        };
        let dt_automatic = scene.run.dt == Setting::Auto;
        let limiting = timestep::limiting_term(&law, &inertia, load, &piston);
        check_step_count(&origin, &scene, dt, limiting)?;
        scene.run.dt = Setting::Value(dt);
        let record_interval = scene.run.record_interval.or(scene.run.t_end / 1000.0);
        if scene.run.t_end / record_interval > MAX_ROWS {
            return Err(InputError::new(
                origin,
                "run.record_interval",
                format!(
                    "{record_interval:e} s would record {:.3e} rows over run.t_end = {:e} s; \
                     at most {MAX_ROWS:e} rows: use at least {:e} s",
                    scene.run.t_end / record_interval,
                    scene.run.t_end,
                    scene.run.t_end / MAX_ROWS
                ),
            ));
        }
        scene.run.record_interval = Setting::Value(record_interval);
        let every = scene.run.checkpoint_interval;
        if every > 0.0 && every < dt {
            return Err(InputError::new(
                origin,
                "run.checkpoint_interval",
                format!(
                    "{} s is shorter than one step (run.dt = {} s): use 0 or at least the step",
                    crate::engine::short(every),
                    crate::engine::short(dt)
                ),
            ));
        }
        let pressure_window = scene.run.pressure_window.or(scene.piston.t_max / 20.0);
        scene.run.pressure_window = Setting::Value(pressure_window);
        Ok(Resolved {
            scene,
            centres,
            motion,
            origin,
            dt,
            dt_reason,
            dt_automatic,
            record_interval,
            pressure_window,
            piston_mass,
            custom_law,
            radii,
            settled,
            settled_contacts,
        })
    }

    /// [`Resolved::new`] for a scene built in code: errors name it `(in memory)`, and a
    /// relative packing file is relative to the working directory.
    pub fn in_memory(scene: &Scene) -> Result<Self, InputError> {
        Self::new(scene, Path::new("(in memory)"))
    }

    /// The same scene, to run beside `jobs − 1` others: `run.threads = "auto"` becomes the
    /// machine's cores divided among the jobs (at least 1), so that the runs do not compete for
    /// cores. The output is the same for any number of threads.
    pub fn sharing_cores(&self, jobs: usize) -> Self {
        let mut shared = self.clone();
        if shared.scene.run.threads == Setting::Auto {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            shared.scene.run.threads = Setting::Value((cores / jobs.max(1)).max(1) as f64);
        }
        shared
    }

    /// The same scene and packing on another engine.
    pub fn on_engine(&self, kind: crate::engine::EngineKind) -> Self {
        let mut other = self.clone();
        other.scene.run.engine = kind;
        other
    }

    /// The contact law, between the packing's elements.
    pub fn law(&self) -> Law {
        self.custom_law.clone().unwrap_or_else(|| {
            self.scene
                .contact_law_of(sizes_of(&self.scene, &self.radii))
        })
    }

    /// The packing's radii: every element's, or the one radius.
    pub fn radii(&self) -> Radii<'_> {
        Radii {
            radius: self.scene.material.radius,
            radii: &self.radii,
        }
    }

    /// Mass and moment of inertia of one element.
    pub fn inertia(&self) -> Inertia {
        self.scene.inertia()
    }

    /// The engine and its own settings.
    pub fn engine(&self) -> Choice {
        self.scene.engine_choice()
    }

    /// What every engine reads.
    pub fn engine_settings(&self) -> Settings {
        self.scene.engine_settings(self.dt)
    }

    /// The elements at their initial centres, with the motion the packing file gave them, else
    /// at rest.
    pub fn placements(&self) -> Vec<Placement> {
        self.centres
            .iter()
            .enumerate()
            .map(|(k, &position)| {
                let motion = self.motion.get(k).copied().unwrap_or_default();
                Placement {
                    position,
                    velocity: motion.velocity,
                    spin: motion.spin,
                }
            })
            .collect()
    }

    /// The packing's top at t = 0 (m), the top of the highest element: where the piston starts
    /// resting, and the strain's reference height.
    pub fn initial_piston_y(&self) -> f64 {
        top_of(&self.centres, self.radii())
    }

    /// Height of the piston's face at t = 0 (m): `piston.start_gap` above the packing's top.
    pub fn piston_start_y(&self) -> f64 {
        self.initial_piston_y() + self.scene.piston.start_gap
    }

    /// Steps to `t_end` and the relaxation after it (`run.relax`), the most a run takes.
    pub fn total_steps(&self) -> u64 {
        ((self.scene.run.t_end + self.scene.run.relax) / self.dt).round() as u64
    }

    /// The step at `run.t_end`, after which the run relaxes (`run.relax`).
    pub fn relax_from_step(&self) -> u64 {
        (self.scene.run.t_end / self.dt).round() as u64
    }

    /// Steps in the window of the averaged pressure (at least 1).
    pub fn window_steps(&self) -> usize {
        ((self.pressure_window / self.dt).round() as usize).max(1)
    }

    /// Steps between recorded rows.
    pub fn record_every(&self) -> u64 {
        ((self.record_interval / self.dt).round() as u64).max(1)
    }

    /// Steps between checkpoints, if `run.checkpoint_interval` asks for them.
    pub fn checkpoint_every(&self) -> Option<u64> {
        let every = self.scene.run.checkpoint_interval;
        (every > 0.0).then(|| ((every / self.dt).round() as u64).max(1))
    }
}
