//! `dem2d collide`: binary collisions of two identical elements, one JSON object each.

use dem2d::engine::EngineKind;
use dem2d::scene::{engine_setting, Scene};
use dem2d::studies::collide::{check_overrides, Collider, Impact};

use super::{emit, Failure};
use dem2d::run::interrupt::Cancel;

#[derive(clap::Args)]
pub(super) struct Collide {
    /// Relative approach speed V (m/s); each element moves at V/2.
    #[arg(long, allow_negative_numbers = true)]
    v0: f64,
    /// Angle of the relative velocity to the line of centres (degrees), in [0, 90).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    angle: f64,
    /// Initial angular velocity of both elements (rad/s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    spin: f64,
    /// Number of collisions: the pair is sent in again at the same speed, with its memory.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    repeat: u32,
    /// The engine (same as --set run.engine=...).
    #[arg(long, value_enum)]
    engine: Option<EngineKind>,
    /// Override a scene key, e.g. contact.p_pl=1e9 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl Collide {
    pub(super) fn execute(self, cancel: &Cancel) -> Result<(), Failure> {
        let mut set = self.set;
        set.extend(self.engine.map(engine_setting));
        let impact = Impact {
            speed: self.v0,
            angle_degrees: self.angle,
            spin: self.spin,
        };
        impact.validate()?;
        check_overrides(&set)?;
        let scene = Scene::with_overrides(&set)?;
        let mut collider = Collider::new(&scene, impact)?.cancelled_by(cancel);
        for _ in 0..self.repeat {
            if cancel.requested().is_some() {
                break;
            }
            let report = collider.collide(None)?;
            emit(&serde_json::to_string(&report).expect("a report serializes"))?;
        }
        Ok(())
    }
}
