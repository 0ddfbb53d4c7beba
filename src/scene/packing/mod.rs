//! Initial positions: the generators of `packing.kind`, all seeded (PCG64, uniform deviates
//! taken from the raw 64-bit output so that they do not depend on a distribution library's
//! version), and the checks every packing must pass: inside the box and no overlaps.

mod deposition;
mod file;
mod lattice;
mod loose;

use std::path::Path;

use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::{InputError, PackingKind, RadiusDistribution, Scene, Setting, Top};
use crate::cells::close_pairs;

pub use file::write as write_file;

/// An element's initial velocity (m/s) and spin (rad/s), from a packing file.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// `(vx, vy)`.
    pub velocity: [f64; 2],
    /// `omega`.
    pub spin: f64,
}

/// A packing: the centres, the elements' initial motion when a packing file gives one (empty:
/// every element at rest), and their radii when they are not all `material.radius` (empty: a
/// packing of one size).
#[derive(Clone, Debug, Default)]
pub struct Packed {
    /// The centres (m).
    pub centres: Vec<[f64; 2]>,
    /// Each element's initial motion, or none.
    pub motion: Vec<Motion>,
    /// Each element's radius (m), or none.
    pub radii: Vec<f64>,
}

/// `count` radii drawn from `distribution` (none for [`RadiusDistribution::Mono`]); the
/// log-normal's normal deviates by Box and Muller's transform of two uniform ones.
fn draw_radii(distribution: RadiusDistribution, count: usize, rng: &mut impl Rng01) -> Vec<f64> {
    match distribution {
        RadiusDistribution::Mono => Vec::new(),
        RadiusDistribution::Uniform([low, high]) => (0..count)
            .map(|_| low + rng.uniform() * (high - low))
            .collect(),
        RadiusDistribution::Lognormal { median, sigma } => (0..count)
            .map(|_| {
                let (u, v) = (1.0 - rng.uniform(), rng.uniform());
                let normal = (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos();
                median * (sigma * normal).exp()
            })
            .collect(),
    }
}

/// The radius of every element: `radii` given, or `radius` for all.
#[derive(Clone, Copy)]
pub struct Radii<'a> {
    /// The one radius (m) of a packing of one size.
    pub radius: f64,
    /// Each element's radius (m), or empty.
    pub radii: &'a [f64],
}

impl Radii<'_> {
    /// Every element of radius `radius` (m).
    pub fn one(radius: f64) -> Radii<'static> {
        Radii { radius, radii: &[] }
    }

    /// Element k's radius (m).
    pub fn of(&self, k: usize) -> f64 {
        self.radii.get(k).copied().unwrap_or(self.radius)
    }

    /// The largest radius (m).
    pub fn largest(&self) -> f64 {
        self.radii.iter().copied().fold(
            if self.radii.is_empty() {
                self.radius
            } else {
                0.0
            },
            f64::max,
        )
    }

    /// The smallest radius (m).
    pub fn smallest(&self) -> f64 {
        self.radii.iter().copied().fold(
            if self.radii.is_empty() {
                self.radius
            } else {
                f64::INFINITY
            },
            f64::min,
        )
    }
}

/// Relative tolerance of the overlap and box checks: touching discs made by the generators sit
/// at d = 2r up to round-off.
const TOLERANCE: f64 = 1e-9;

/// A source of uniform deviates in [0, 1).
pub trait Rng01 {
    /// The next deviate.
    fn uniform(&mut self) -> f64;
}

impl Rng01 for Pcg64 {
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Makes the packing the scene asks for. `scene_file` names the scene in errors and resolves a
/// relative `packing.file`.
pub fn generate(scene: &Scene, scene_file: &Path) -> Result<Packed, InputError> {
    let p = &scene.packing;
    let radius = scene.material.radius;
    let origin = scene_file.display().to_string();
    let origin = origin.as_str();
    let scene_dir = scene_file.parent().unwrap_or(Path::new("."));
    if let (Setting::Value(height), RadiusDistribution::Mono) = (p.height, p.radius_distribution) {
        // No packing of equal discs is denser than the hexagonal one, π/(2√3); discs of several
        // radii may pack denser, and `fits` checks what they made.
        let densest = std::f64::consts::PI / (2.0 * 3f64.sqrt());
        let capacity = densest * p.width * height / (std::f64::consts::PI * radius * radius);
        if p.kind != PackingKind::File && p.count as f64 > capacity {
            return Err(InputError::new(
                origin,
                "packing.count",
                format!(
                    "{} elements of radius {radius} m cannot fit a box {} m × {height} m (at most \
                     {} even hexagonally packed)",
                    p.count, p.width, capacity as usize
                ),
            ));
        }
    }
    let mut rng = Pcg64::seed_from_u64(p.seed);
    // A flat top: three rows more, then the `count` lowest kept.
    let row = (p.width / (2.0 * radius)).floor().max(1.0) as usize;
    let made = match p.top {
        Top::Rough => p.count,
        Top::Flat => p.count + 3 * row,
    };
    let mut radii = draw_radii(p.radius_distribution, made, &mut rng);
    let generated = match p.kind {
        PackingKind::Deposition if radii.is_empty() => {
            deposition::deposit(p.width, &vec![radius; made], &mut rng)
        }
        PackingKind::Deposition => deposition::deposit(p.width, &radii, &mut rng),
        PackingKind::Loose => loose::loose(made, p.width, radius, p.fraction, &mut rng),
        PackingKind::Lattice => lattice::lattice(made, p.width, radius, p.jitter, &mut rng),
        PackingKind::Column => Ok((0..made)
            .map(|k| [0.5 * p.width, radius + 2.0 * radius * k as f64])
            .collect()),
        PackingKind::File => {
            let path = scene_dir.join(p.file.as_ref().expect("validated: file is set"));
            let listing = file::read(&path)
                .map_err(|e| InputError::new(path.display().to_string(), "packing.file", e))?;
            if let Some(k) = listing
                .radii
                .iter()
                .flatten()
                .position(|&r| !(r > 0.0 && r.is_finite()))
            {
                return Err(InputError::new(
                    path.display().to_string(),
                    "packing.file",
                    format!(
                        "line {}: `radius` = {} m; a radius must be a finite number > 0 m",
                        k + 2,
                        listing.radii.as_ref().expect("found in it")[k],
                    ),
                ));
            }
            // A file whose radii are all the scene's is a packing of one size.
            let radii = listing
                .radii
                .filter(|radii| radii.iter().any(|&r| r != radius))
                .unwrap_or_default();
            let centres = listing.centres;
            if centres.len() != p.count {
                return Err(InputError::new(
                    path.display().to_string(),
                    "packing.count",
                    format!(
                        "is {} but the file lists {} elements: set packing.count = {}",
                        p.count,
                        centres.len(),
                        centres.len()
                    ),
                ));
            }
            let sizes = Radii {
                radius,
                radii: &radii,
            };
            check(&centres, p.width, sizes, |k| format!("line {}", k + 2))
                .map_err(|e| InputError::new(path.display().to_string(), "packing.file", e))?;
            return Ok(Packed {
                centres: fits(centres, sizes, scene, origin)?,
                motion: listing.motion.unwrap_or_default(),
                radii,
            });
        }
    }
    .map_err(|e| InputError::new(origin, "packing.kind", e))?;
    let kept = lowest(&generated, p.count);
    let generated: Vec<[f64; 2]> = kept.iter().map(|&k| generated[k]).collect();
    if !radii.is_empty() {
        radii = kept.iter().map(|&k| radii[k]).collect();
    }
    let sizes = Radii {
        radius,
        radii: &radii,
    };
    check(&generated, p.width, sizes, |k| format!("element {k}"))
        .map_err(|e| InputError::new(origin, "packing.kind", format!("generator defect: {e}")))?;
    Ok(Packed {
        centres: fits(generated, sizes, scene, origin)?,
        motion: Vec::new(),
        radii,
    })
}

/// The packing must fit under `packing.height` when one is given.
fn fits(
    centres: Vec<[f64; 2]>,
    radii: Radii,
    scene: &Scene,
    origin: &str,
) -> Result<Vec<[f64; 2]>, InputError> {
    if let Setting::Value(height) = scene.packing.height {
        let top = top_of(&centres, radii);
        if top > height {
            return Err(InputError::new(
                origin,
                "packing.count",
                format!(
                    "{} elements need a box {top:.4} m tall with this packing, but packing.height \
                     is {height} m",
                    centres.len()
                ),
            ));
        }
        let gap = scene.piston.start_gap;
        if top + gap > height {
            return Err(InputError::new(
                origin,
                "piston.start_gap",
                format!(
                    "{gap} m above the packing's top at {top:.4} m puts the piston above \
                     packing.height = {height} m"
                ),
            ));
        }
    }
    Ok(centres)
}

/// The indices of the `count` elements with the lowest centres (ties: the lower index), in
/// their order: the packing cut level at the height of the highest kept centre
/// (`packing.top = "flat"`).
fn lowest(centres: &[[f64; 2]], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..centres.len()).collect();
    if centres.len() <= count {
        return order;
    }
    order.sort_by(|&a, &b| centres[a][1].total_cmp(&centres[b][1]).then(a.cmp(&b)));
    let mut kept = order[..count].to_vec();
    kept.sort_unstable();
    kept
}

/// Height of the packing's top: of the highest element's top.
pub fn top_of(centres: &[[f64; 2]], radii: Radii) -> f64 {
    if radii.radii.is_empty() {
        return highest_centre(centres) + radii.radius;
    }
    (0..centres.len())
        .map(|k| centres[k][1] + radii.of(k))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The area fraction of the bulk of a packing in a box of width `width`: the area of the
/// elements whose centres lie in the middle 60 % of the height of the highest centre, away from
/// the floor and the free top, over the area of that band.
pub fn bulk_fraction(centres: &[[f64; 2]], radii: Radii, width: f64) -> f64 {
    let top = highest_centre(centres);
    let (low, high) = (0.2 * top, 0.8 * top);
    let area: f64 = (0..centres.len())
        .filter(|&k| centres[k][1] >= low && centres[k][1] < high)
        .map(|k| std::f64::consts::PI * radii.of(k) * radii.of(k))
        .sum();
    area / (width * (high - low))
}

/// Height of the highest centre.
fn highest_centre(centres: &[[f64; 2]]) -> f64 {
    centres
        .iter()
        .map(|c| c[1])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Most diameters a centre may lie above the floor, as the box's width is bounded.
const MAX_HEIGHT: f64 = 1e6;

/// Every centre inside the box (r ≤ x ≤ W − r, r ≤ y ≤ 2r·10⁶) and no two closer than 2r.
pub fn check(
    centres: &[[f64; 2]],
    width: f64,
    radii: Radii,
    name: impl Fn(usize) -> String,
) -> Result<(), String> {
    for (k, &[x, y]) in centres.iter().enumerate() {
        let radius = radii.of(k);
        let slack = TOLERANCE * radius;
        if x < radius - slack || x > width - radius + slack || y < radius - slack {
            return Err(format!(
                "{}: centre ({x}, {y}) is outside the box: need {radius} ≤ x ≤ {} and y ≥ \
                 {radius} (r = {radius} m, W = {width} m)",
                name(k),
                width - radius
            ));
        }
        if y > MAX_HEIGHT * 2.0 * radius {
            return Err(format!(
                "{}: centre ({x}, {}) is {} diameters above the floor; at most {MAX_HEIGHT:e} \
                 (so far up, a position no longer resolves an overlap of the radius)",
                name(k),
                crate::engine::short(y),
                crate::engine::short(y / (2.0 * radius))
            ));
        }
    }
    let xs: Vec<f64> = centres.iter().map(|c| c[0]).collect();
    let ys: Vec<f64> = centres.iter().map(|c| c[1]).collect();
    let close = close_pairs(&xs, &ys, 2.0 * radii.largest() * (1.0 - TOLERANCE));
    let overlapping = close.iter().find(|&&(i, j)| {
        let (i, j) = (i as usize, j as usize);
        let contact = radii.of(i) + radii.of(j);
        (xs[i] - xs[j]).hypot(ys[i] - ys[j]) < contact * (1.0 - TOLERANCE)
    });
    if let Some(&(i, j)) = overlapping {
        let (i, j) = (i as usize, j as usize);
        let distance = (xs[i] - xs[j]).hypot(ys[i] - ys[j]);
        return Err(format!(
            "{} and {} overlap: centres {distance} m apart, less than r_i + r_j = {} m",
            name(i),
            name(j),
            radii.of(i) + radii.of(j)
        ));
    }
    Ok(())
}

/// Square cells of side `cell` over [0, W] × [0, ∞) for the generators' neighbour queries.
struct Grid {
    cell: f64,
    columns: usize,
    rows: Vec<Vec<Vec<usize>>>,
}

impl Grid {
    fn new(width: f64, cell: f64) -> Self {
        Grid {
            cell,
            columns: (width / cell) as usize + 1,
            rows: Vec::new(),
        }
    }

    fn column(&self, x: f64) -> usize {
        ((x.max(0.0) / self.cell) as usize).min(self.columns - 1)
    }

    fn insert(&mut self, k: usize, c: [f64; 2]) {
        let row = (c[1].max(0.0) / self.cell) as usize;
        if self.rows.len() <= row {
            self.rows
                .resize_with(row + 1, || vec![Vec::new(); self.columns]);
        }
        let column = self.column(c[0]);
        self.rows[row][column].push(k);
    }

    /// Elements in the cells covering [x − reach, x + reach] × [y − reach, y + reach].
    fn near(&self, x: f64, y: f64, reach: f64) -> impl Iterator<Item = usize> + '_ {
        let end = (((y + reach).max(0.0) / self.cell) as usize + 1).min(self.rows.len());
        let start = (((y - reach).max(0.0) / self.cell) as usize).min(end);
        self.cells(x, reach, start..end)
    }

    /// Elements in the columns covering [x − reach, x + reach], at any height.
    fn near_column(&self, x: f64, reach: f64) -> impl Iterator<Item = usize> + '_ {
        self.cells(x, reach, 0..self.rows.len())
    }

    fn cells(
        &self,
        x: f64,
        reach: f64,
        rows: std::ops::Range<usize>,
    ) -> impl Iterator<Item = usize> + '_ {
        let columns = self.column(x - reach)..self.column(x + reach) + 1;
        self.rows[rows]
            .iter()
            .flat_map(move |row| row[columns.clone()].iter().flatten().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packed(settings: &[&str]) -> Vec<[f64; 2]> {
        let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
        let scene = Scene::with_overrides(&settings).unwrap();
        generate(&scene, Path::new("test.toml")).unwrap().centres
    }

    #[test]
    fn deposition_is_dense_and_seeded() {
        let settings = ["packing.count=600", "packing.width=0.4"];
        let centres = packed(&settings);
        assert_eq!(centres.len(), 600);
        let fraction = bulk_fraction(&centres, Radii::one(0.01), 0.4);
        // Visscher–Bolsterli: near 0.82 (measured 0.79 in this narrow box, 0.82 at W = 2 m).
        assert!(fraction > 0.76 && fraction < 0.86, "{fraction}");
        assert_eq!(centres, packed(&settings));
        assert_ne!(
            centres,
            packed(&["packing.count=600", "packing.width=0.4", "packing.seed=2"])
        );
    }

    #[test]
    fn deposition_keeps_every_disc_inside_the_box_and_apart() {
        // Each of these once failed the packing check. Seed 2 at W = 0.5 m rolled a disc
        // through the right wall: it started a roll at the wall and found the wall's angle a
        // rounding error behind its own. Seeds 22 at W = 0.37 m and 11 at 0.5 m dropped a disc
        // through one it touched as it rolled off a pivot's equator, its contact height a
        // rounding error above the start of the fall.
        for (seed, width) in [
            (2, "0.5"),
            (11, "0.5"),
            (22, "0.37"),
            (23, "0.37"),
            (26, "1.0"),
        ] {
            for seed in [seed, seed + 100] {
                let settings = [
                    "packing.count=800".to_string(),
                    format!("packing.width={width}"),
                    format!("packing.seed={seed}"),
                ];
                let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
                assert_eq!(packed(&settings).len(), 800, "{settings:?}");
            }
        }
    }

    #[test]
    fn loose_and_lattice_packings_fill_as_asked() {
        let loose = packed(&[
            "packing.kind=loose",
            "packing.count=400",
            "packing.width=0.5",
            "packing.fraction=0.4",
        ]);
        assert_eq!(loose.len(), 400);
        let lattice = packed(&[
            "packing.kind=lattice",
            "packing.count=400",
            "packing.width=0.5",
            "packing.jitter=0.2",
        ]);
        assert_eq!(lattice.len(), 400);
        let fraction = bulk_fraction(&lattice, Radii::one(0.01), 0.5);
        // Hexagonal at spacing 2r·1.2: π/(2√3)/1.2² ≈ 0.63.
        assert!((fraction - 0.63).abs() < 0.04, "{fraction}");
        let fraction = bulk_fraction(&loose, Radii::one(0.01), 0.5);
        assert!((fraction - 0.4).abs() < 0.04, "{fraction}");
    }

    #[test]
    fn overlaps_and_escapes_are_named() {
        let overlap = check(&[[0.02, 0.02], [0.035, 0.02]], 1.0, Radii::one(0.01), |k| {
            format!("line {}", k + 2)
        });
        assert!(overlap.unwrap_err().contains("line 2 and line 3"));
        let outside = check(&[[0.005, 0.02]], 1.0, Radii::one(0.01), |k| {
            format!("line {}", k + 2)
        });
        assert!(outside.unwrap_err().contains("line 2"));
    }

    #[test]
    fn too_many_elements_for_the_box_are_refused() {
        let settings: Vec<String> = [
            "packing.count=5000",
            "packing.width=0.4",
            "packing.height=0.4",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let scene = Scene::with_overrides(&settings).unwrap();
        let message = generate(&scene, Path::new("test.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("packing.count") && message.contains("cannot fit"),
            "{message}"
        );
    }

    #[test]
    fn the_drawn_radii_follow_their_distribution() {
        let mut rng = Pcg64::seed_from_u64(3);
        let uniform = draw_radii(
            RadiusDistribution::Uniform([0.008, 0.012]),
            20_000,
            &mut rng,
        );
        assert!(uniform.iter().all(|r| (0.008..0.012).contains(r)));
        let mean = uniform.iter().sum::<f64>() / 20_000.0;
        // The mean's standard error is 0.004/√12/√20000 = 8·10⁻⁶ m.
        assert!((mean - 0.01).abs() < 4e-5, "{mean}");
        let (median, sigma) = (0.01, 0.2);
        let lognormal = draw_radii(
            RadiusDistribution::Lognormal { median, sigma },
            20_000,
            &mut rng,
        );
        let logs: Vec<f64> = lognormal.iter().map(|r| (r / median).ln()).collect();
        let mean_log = logs.iter().sum::<f64>() / 20_000.0;
        let sd_log = (logs.iter().map(|l| (l - mean_log).powi(2)).sum::<f64>() / 19_999.0).sqrt();
        // Standard errors: σ/√n = 1.4·10⁻³ for the mean, σ/√(2n) = 10⁻³ for the deviation.
        assert!(mean_log.abs() < 6e-3, "{mean_log}");
        assert!((sd_log - sigma).abs() < 5e-3, "{sd_log}");
        assert!(draw_radii(RadiusDistribution::Mono, 10, &mut rng).is_empty());
    }
}
