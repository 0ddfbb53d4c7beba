//! Ranges of every scene key. A violation is reported as (key, allowed range and value found).

use super::{DriveKind, PackingKind, RadiusDistribution, Scene, Setting};
use crate::engine::short;

type Check = Result<(), (&'static str, String)>;

/// Most elements a scene may hold (memory of the arrays and the pair table).
const MAX_ELEMENTS: usize = 10_000_000;
/// Most packings per value of a sweep, in `[sweep]` as on the command line (`--seeds`).
pub const MAX_SEEDS: u32 = 10_000;
/// Most element diameters across the box (the packing grids have one column per diameter).
const MAX_ACROSS: f64 = 1e6;

fn positive(key: &'static str, value: f64) -> Check {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err((
            key,
            format!("must be a finite number > 0, found {}", short(value)),
        ))
    }
}

fn non_negative(key: &'static str, value: f64) -> Check {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err((
            key,
            format!("must be a finite number ≥ 0, found {}", short(value)),
        ))
    }
}

fn finite(key: &'static str, value: f64) -> Check {
    if value.is_finite() {
        Ok(())
    } else {
        Err((
            key,
            format!("must be a finite number, found {}", short(value)),
        ))
    }
}

fn positive_or_auto(key: &'static str, value: Setting) -> Check {
    match value {
        Setting::Auto => Ok(()),
        Setting::Value(v) => positive(key, v).map_err(|_| {
            (
                key,
                format!(
                    "must be \"auto\" or a finite number > 0, found {}",
                    short(v)
                ),
            )
        }),
    }
}

fn open_interval(key: &'static str, value: f64, low: f64, high: f64) -> Check {
    if value > low && value < high {
        Ok(())
    } else {
        Err((
            key,
            format!("must lie in ({low}, {high}), found {}", short(value)),
        ))
    }
}

/// What each key allows, in words, for messages about values that do not parse.
pub fn allowed(key: &str) -> Option<&'static str> {
    Some(match key {
        "version" => "1",
        "description" => "a string",
        "gravity" => "[g_x, g_y] in m/s², two finite numbers (e.g. [0, -9.81])",
        "settle.time" => "a time > 0 in s (the settle's longest)",
        "settle.damping" => "a number in (0, 1)",
        "settle.tolerance" => "a number in (0, 1)",
        "material.youngs_modulus" | "material.density" | "material.radius" => "a finite number > 0",
        "material.poisson_ratio" => "a number in (-1, 0.5)",
        "material.shape" => "\"sphere\" or \"disc\"",
        "material.thickness"
        | "piston.mass"
        | "packing.height"
        | "run.record_interval"
        | "run.dt" => "\"auto\" or a finite number > 0",
        "contact.p_pl" => "a pressure > 0 in Pa, or inf",
        "contact.hertz_constant" => "\"paper\" or \"textbook\"",
        "contact.shear_stiffness" | "piston.t_max" | "packing.width" | "run.t_end" => {
            "a finite number > 0"
        }
        "contact.friction" | "walls.friction" | "piston.f0" | "piston.start_gap" => {
            "a finite number ≥ 0"
        }
        "piston.velocity" => "a finite number in m/s (negative: downwards)",
        "piston.speed" => "a finite number > 0 in m/s (velocity drive only)",
        "piston.stroke" => "a finite number > 0 in m (velocity drive only)",
        "piston.drive" => "\"force\" or \"velocity\"",
        "piston.profile" => "\"sin2\" or \"constant\" (velocity drive only)",
        "contact.memory" => "true or false",
        "contact.law" => {
            "\"danylenko_mykulyak\", \"thornton_ning\", \"walton_braun\" or \"viscoelastic_hertz\""
        }
        "contact.thornton_ning.unloading" => "\"thornton_ning\" or \"liggghts\"",
        "packing.kind" => "\"deposition\", \"loose\", \"lattice\", \"column\" or \"file\"",
        "packing.count" => "a whole number in [1, 10000000]",
        "packing.seed" => "a whole number ≥ 0",
        "packing.fraction" => "a number in [0.001, 0.5]",
        "packing.jitter" => "a number in [0, 0.5)",
        "packing.file" => "a path to a CSV file",
        "packing.top" => "\"rough\" or \"flat\" (not with kind = \"file\")",
        "packing.radius_distribution" => {
            "\"mono\", { uniform = [r_min, r_max] } or { lognormal = { median = …, sigma = … } } \
             (radii in m, kind = \"deposition\" only)"
        }
        "run.engine" => "\"rapier\" or \"reference\"",
        "run.rapier_response" => "\"sensors\", \"solver_groups\" or \"hook\"",
        "record.force_chains" => "true or false",
        "record.png" => "true or false",
        "record.pair_figures" => "true or false",
        "record.pair_interval" => "0 (every step) or a time in s, at most 10⁸ rows over run.t_end",
        "record.report" => "true or false",
        "record.dump_interval" => "0 (no dumps) or a time in s, at most 10⁵ dumps over run.t_end",
        "record.vtk_format" => "\"binary\" (zlib-compressed) or \"ascii\"",
        "record.vtk_interval" => "0 (no frames) or a time in s, at most 10⁵ frames over run.t_end",
        "record.pairs" => "a list of [i, j] element indices, i ≠ j, or \"auto\"",
        "run.pressure_window" => {
            "\"auto\" or a time in s, at most the larger of run.t_end and piston.t_max/20"
        }
        "run.accuracy" => "\"fast\", \"default\" or \"fine\"",
        "run.relax" => "a time ≥ 0 in s",
        "run.rest_energy" => "a number in (0, 1)",
        "run.rapier_pipeline" => "\"skin\" or \"every_step\"",
        "run.max_approach_over_r" => "a number in (0, 1)",
        "run.max_energy_error" => "a number in (0, 1]",
        "run.threads" => "\"auto\" or a whole number in [1, 1024]",
        "run.checkpoint_interval" => {
            "0 (only at the end) or a time in s, at least run.dt, at most 10⁵ checkpoints"
        }
        _ => return None,
    })
}

/// Checks every key of the scene against its allowed range.
pub fn check(scene: &Scene) -> Check {
    if scene.version != 1 {
        return Err(("version", format!("must be 1, found {}", scene.version)));
    }
    let m = &scene.material;
    positive("material.youngs_modulus", m.youngs_modulus)?;
    open_interval("material.poisson_ratio", m.poisson_ratio, -1.0, 0.5)?;
    positive("material.density", m.density)?;
    positive("material.radius", m.radius)?;
    positive_or_auto("material.thickness", m.thickness)?;
    if m.shape == super::Shape::Sphere && m.thickness != Setting::Auto {
        return Err((
            "material.thickness",
            "applies to discs only (material.shape = \"disc\"); leave it \"auto\" for spheres"
                .to_string(),
        ));
    }

    let c = &scene.contact;
    if c.p_pl.is_nan() || c.p_pl <= 0.0 {
        return Err((
            "contact.p_pl",
            format!("must be > 0 Pa or inf (elastic), found {}", short(c.p_pl)),
        ));
    }
    positive("contact.shear_stiffness", c.shear_stiffness)?;
    c.tables.check()?;
    non_negative("contact.friction", c.friction)?;
    non_negative("walls.friction", scene.walls.friction)?;

    if let Some(g) = scene.gravity {
        if !g.iter().all(|a| a.is_finite()) {
            return Err((
                "gravity",
                format!("must be two finite numbers [g_x, g_y] in m/s², found {g:?}"),
            ));
        }
    }
    if let Some(settle) = &scene.settle {
        positive("settle.time", settle.time)?;
        if !(settle.damping > 0.0 && settle.damping < 1.0) {
            return Err((
                "settle.damping",
                format!("must lie in (0, 1), found {}", short(settle.damping)),
            ));
        }
        if !(settle.tolerance > 0.0 && settle.tolerance < 1.0) {
            return Err((
                "settle.tolerance",
                format!("must lie in (0, 1), found {}", short(settle.tolerance)),
            ));
        }
        if scene.gravity.is_none_or(|[gx, gy]| gx == 0.0 && gy == 0.0) {
            return Err((
                "settle.time",
                "a settle brings the packing to rest under its weight: it needs gravity, e.g. \
                 gravity = [0, -9.81]"
                    .into(),
            ));
        }
    }
    let p = &scene.piston;
    non_negative("piston.f0", p.f0)?;
    positive("piston.t_max", p.t_max)?;
    positive_or_auto("piston.mass", p.mass)?;
    non_negative("piston.start_gap", p.start_gap)?;
    finite("piston.velocity", p.velocity)?;
    match p.drive {
        DriveKind::Force => {
            for (key, given) in [
                ("piston.speed", p.speed.is_some()),
                ("piston.stroke", p.stroke.is_some()),
                ("piston.profile", p.profile.is_some()),
            ] {
                if given {
                    return Err((
                        key,
                        "belongs to the velocity drive: set piston.drive = \"velocity\", or \
                         leave it out"
                            .into(),
                    ));
                }
            }
        }
        DriveKind::Velocity => {
            match (p.speed, p.stroke) {
                (Some(speed), None) => positive("piston.speed", speed)?,
                (None, Some(stroke)) => positive("piston.stroke", stroke)?,
                (Some(_), Some(_)) => {
                    return Err((
                        "piston.stroke",
                        "and piston.speed both set the velocity drive's speed: give one".into(),
                    ))
                }
                (None, None) => {
                    return Err((
                        "piston.speed",
                        "the velocity drive needs its peak speed in m/s (> 0, downwards), or \
                         piston.stroke, its descent over t_max in m"
                            .into(),
                    ))
                }
            }
            if p.velocity != 0.0 {
                return Err((
                    "piston.velocity",
                    "under the velocity drive the profile gives the piston's velocity: leave \
                     it 0"
                        .into(),
                ));
            }
        }
    }

    if let Some(sweep) = &scene.sweep {
        if sweep.seeds == 0 || sweep.seeds > MAX_SEEDS {
            return Err((
                "sweep.seeds",
                format!("must lie in [1, {MAX_SEEDS}], found {}", sweep.seeds),
            ));
        }
    }

    let k = &scene.packing;
    if k.count == 0 || k.count > MAX_ELEMENTS {
        return Err((
            "packing.count",
            format!("must lie in [1, {MAX_ELEMENTS}], found {}", k.count),
        ));
    }
    positive("packing.width", k.width)?;
    if k.width > MAX_ACROSS * 2.0 * m.radius {
        return Err((
            "packing.width",
            format!(
                "must be at most {MAX_ACROSS:e} diameters ({} m), found {}",
                short(MAX_ACROSS * 2.0 * m.radius),
                short(k.width)
            ),
        ));
    }
    if k.width < 2.0 * m.radius {
        return Err((
            "packing.width",
            format!(
                "must be at least one diameter 2r = {} m, found {}",
                short(2.0 * m.radius),
                short(k.width)
            ),
        ));
    }
    if !(k.fraction >= 1e-3 && k.fraction <= 0.5) {
        return Err((
            "packing.fraction",
            format!(
                "must lie in [0.001, 0.5] (a sparser packing spreads the elements over a box \
                 too tall to grid), found {}",
                short(k.fraction)
            ),
        ));
    }
    positive_or_auto("packing.height", k.height)?;
    if !(k.jitter >= 0.0 && k.jitter < 0.5) {
        return Err((
            "packing.jitter",
            format!("must lie in [0, 0.5), found {}", short(k.jitter)),
        ));
    }
    match (k.kind, &k.file) {
        (PackingKind::File, None) => {
            return Err(("packing.file", "is required with kind = \"file\"".into()))
        }
        (kind, Some(_)) if kind != PackingKind::File => {
            return Err((
                "packing.file",
                "is only allowed with kind = \"file\"".into(),
            ))
        }
        _ => {}
    }
    match k.radius_distribution {
        RadiusDistribution::Mono => {}
        _ if k.kind != PackingKind::Deposition => {
            return Err((
                "packing.radius_distribution",
                "draws radii for kind = \"deposition\" only (a packing file gives its own in a \
                 `radius` column)"
                    .into(),
            ))
        }
        RadiusDistribution::Uniform([low, high]) => {
            if !(low > 0.0 && high.is_finite() && high >= low) {
                return Err((
                    "packing.radius_distribution",
                    format!(
                        "uniform = [r_min, r_max] needs 0 < r_min ≤ r_max < ∞ (m), found [{}, {}]",
                        short(low),
                        short(high)
                    ),
                ));
            }
        }
        RadiusDistribution::Lognormal { median, sigma } => {
            if !(median > 0.0 && median.is_finite() && (0.0..=1.0).contains(&sigma)) {
                return Err((
                    "packing.radius_distribution",
                    format!(
                        "lognormal needs a finite median > 0 m and sigma in [0, 1], found median \
                         = {}, sigma = {}",
                        short(median),
                        short(sigma)
                    ),
                ));
            }
        }
    }
    if k.kind == PackingKind::File && k.top == super::Top::Flat {
        return Err((
            "packing.top",
            "\"flat\" cuts a generated packing; a packing file is used as it is: use \"rough\""
                .into(),
        ));
    }

    let r = &scene.run;
    positive_or_auto("run.dt", r.dt)?;
    positive("run.t_end", r.t_end)?;
    non_negative("run.relax", r.relax)?;
    if r.relax > 0.0 && r.t_end < scene.piston.t_max {
        return Err((
            "run.relax",
            format!(
                "relaxes the medium once the load is over: it needs run.t_end ≥ piston.t_max = {} \
                 s, found run.t_end = {} s",
                short(scene.piston.t_max),
                short(r.t_end)
            ),
        ));
    }
    open_interval("run.rest_energy", r.rest_energy, 0.0, 1.0)?;
    open_interval("run.max_approach_over_r", r.max_approach_over_r, 0.0, 1.0)?;
    if !(r.max_energy_error > 0.0 && r.max_energy_error <= 1.0) {
        return Err((
            "run.max_energy_error",
            format!("must lie in (0, 1], found {}", short(r.max_energy_error)),
        ));
    }
    positive_or_auto("run.record_interval", r.record_interval)?;
    positive_or_auto("run.pressure_window", r.pressure_window)?;
    if let Setting::Value(window) = r.pressure_window {
        // The automatic window, t_max/20, is allowed past a short run's end: a resolved
        // scene.toml states it, and must load again.
        let longest = r.t_end.max(scene.piston.t_max / 20.0);
        if window > longest {
            return Err((
                "run.pressure_window",
                format!(
                    "must be \"auto\" or at most the larger of run.t_end and piston.t_max/20 \
                     = {} s, found {}",
                    short(longest),
                    short(window)
                ),
            ));
        }
    }
    if let Setting::Value(n) = r.threads {
        if !(n.fract() == 0.0 && (1.0..=1024.0).contains(&n)) {
            return Err((
                "run.threads",
                format!(
                    "must be \"auto\" or a whole number in [1, 1024], found {}",
                    short(n)
                ),
            ));
        }
    }
    let every = r.checkpoint_interval;
    if !(every == 0.0 || (every > 0.0 && every.is_finite() && r.t_end / every <= 1e5)) {
        return Err((
            "run.checkpoint_interval",
            format!(
                "must be 0 or a time in s giving at most 1e5 checkpoints over run.t_end, found {}",
                short(every)
            ),
        ));
    }
    for (key, interval, what, most) in [
        (
            "record.vtk_interval",
            scene.record.vtk_interval,
            "frames",
            1e5,
        ),
        (
            "record.dump_interval",
            scene.record.dump_interval,
            "dumps",
            1e5,
        ),
        (
            "record.pair_interval",
            scene.record.pair_interval,
            "rows",
            1e8,
        ),
    ] {
        if !(interval == 0.0
            || (interval > 0.0 && interval.is_finite() && r.t_end / interval <= most))
        {
            return Err((
                key,
                format!(
                    "must be 0 or a time in s giving at most {most:e} {what} over run.t_end, \
                     found {}",
                    short(interval)
                ),
            ));
        }
    }

    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    fn error_of(setting: &str) -> String {
        Scene::with_overrides(&[setting.to_string()])
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn each_range_names_its_key() {
        for (setting, key) in [
            ("material.youngs_modulus=0", "material.youngs_modulus"),
            ("material.poisson_ratio=0.5", "material.poisson_ratio"),
            ("material.density=-1", "material.density"),
            ("material.radius=nan", "material.radius"),
            ("contact.p_pl=0", "contact.p_pl"),
            ("contact.p_pl=nan", "contact.p_pl"),
            ("contact.friction=-0.1", "contact.friction"),
            ("run.dt=0", "run.dt"),
            ("run.max_approach_over_r=1", "run.max_approach_over_r"),
            ("packing.kind=file", "packing.file"),
        ] {
            let message = error_of(setting);
            assert!(message.contains(key), "{setting}: {message}");
        }
    }

    #[test]
    fn wrong_type_names_the_key_and_what_it_allows() {
        let message = error_of("material.radius=abc");
        assert!(message.contains("material.radius"), "{message}");
        assert!(
            message.contains("allowed: a finite number > 0"),
            "{message}"
        );
        let message = error_of("packing.count=-3");
        assert!(message.contains("[1, 10000000]"), "{message}");
    }

    #[test]
    fn every_key_of_the_scene_has_its_allowance() {
        let table = toml::Table::try_from(Scene::default()).unwrap();
        for (section, value) in &table {
            match value.as_table() {
                Some(keys) => {
                    for key in keys.keys() {
                        let key = format!("{section}.{key}");
                        assert!(super::allowed(&key).is_some(), "{key}");
                    }
                }
                None => assert!(super::allowed(section).is_some(), "{section}"),
            }
        }
    }
}
