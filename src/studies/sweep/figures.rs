//! The sweep's figures: the P(ε) of every value overlaid, the mean over its packings with a band
//! of ± one standard deviation of the pressure, and its energies, panel by panel; for a column,
//! the wave's peak force along it at every value.
//!
//! The packings of a value record their rows at the same times (one scene but the seed), so
//! they are averaged row by row: the mean strain and the mean pressure at each time trace the mean curve,
//! and the band is the mean pressure ± the standard deviation of the pressures at that time.

use std::path::Path;

use super::{Definition, Row};
use crate::engine::ledger::{columns, Extra};
use crate::output::observers::energy_lines;
use crate::output::record::{read_columns, read_columns_where_present};
use crate::output::wave::Speeds;
use crate::report::plots::{grid, line_chart, Band, Panel, PlotError, Series, PALETTE};
use crate::run::OutputError;
use crate::scene::DerivedFrom;
use crate::studies::statistics::mean_and_std;

/// `fig1-deformation.svg`: the averaged P(ε) of every value overlaid, the mean of its completed
/// packings with its band, and the applied pressure against the first value's mean strain;
/// `fig2-energies.svg`: a panel per value (but the elastic one in a sweep of P_pl, drawn in
/// grey in the others: [`energy_panels`]), on the same axes, with every ledger column, drawn
/// from the value's first packing that ran. With `png`, a PNG beside each
/// ([`crate::report::png`]).
pub(super) fn draw_figures(
    definition: &Definition,
    rows: &[Row],
    out: &Path,
    png: bool,
) -> Result<(), OutputError> {
    let mut deformation = Vec::new();
    let mut applied = None;
    let mut energies = Vec::new();
    let mut names = vec![
        "t",
        "strain",
        "strain_avg",
        "pressure_avg",
        "applied_pressure",
    ];
    names.extend(columns(Extra::ALL).iter().map(|c| c.name));
    let mut bands = Vec::new();
    let mut drawn: Vec<(String, Vec<f64>)> = Vec::new();
    let mut packings = 0;
    for (k, value) in definition.values.iter().enumerate() {
        let of_value: Vec<&Row> = rows.iter().filter(|r| &r.value == value).collect();
        // A member under a law without a dashpot has no E_visc: an empty column.
        let read = |r: &&Row| {
            let path = out.join(r.folder()).join("timeseries.csv");
            read_columns_where_present(&path, &names).ok()
        };
        let Some(columns) = of_value.iter().find_map(read) else {
            continue;
        };
        let completed: Vec<Vec<Vec<f64>>> = of_value
            .iter()
            .filter(|r| r.completed())
            .filter_map(read)
            .collect();
        let colour = PALETTE[k % PALETTE.len()];
        let label = value_label(&definition.key, value);
        let (mean, band) = if completed.is_empty() {
            (pairs_of(&columns[2], &columns[3]), None)
        } else {
            packings = packings.max(completed.len());
            mean_curve(&completed, 2, 3)
        };
        let pressures: Vec<f64> = mean.iter().map(|p| p.1).collect();
        let same = drawn
            .iter()
            .find(|(_, earlier)| *earlier == pressures)
            .map(|(name, _)| name.clone());
        deformation.push(Series {
            label: match same {
                Some(name) => format!("{label} (the same curve as {name})"),
                None => label.clone(),
            },
            colour,
            width: 2,
            points: mean.clone(),
        });
        drawn.push((label.clone(), pressures));
        bands.extend(band.map(|points| Band { colour, points }));
        applied.get_or_insert_with(|| Series {
            label: format!("applied f(t)/(W·2r), against the strain of {label}"),
            colour: [120, 120, 120],
            width: 1,
            points: mean
                .iter()
                .zip(&columns[4])
                .map(|(&(strain, _), &p)| (strain, p * 1e-6))
                .collect(),
        });
        let lines = energy_lines(&|name| {
            let y = names.iter().position(|n| *n == name)?;
            // An empty column is one the member's law does not have.
            (!columns[y].is_empty()).then(|| {
                columns[0]
                    .iter()
                    .zip(&columns[y])
                    .map(|(&t, &e)| (t * 1e3, e))
                    .collect()
            })
        });
        energies.push((
            value.clone(),
            Panel {
                caption: label,
                x_label: "time (ms)".into(),
                y_label: "energy (J)".into(),
                lines,
                marks: Vec::new(),
            },
        ));
    }
    deformation.extend(applied);
    let interrupted = rows.iter().filter(|r| r.interrupted()).count();
    let scene = DerivedFrom {
        scene: definition.scene.display().to_string(),
        set: definition.overrides.clone(),
    }
    .label();
    let unfinished = match interrupted {
        0 => String::new(),
        n => format!(" (interrupted: {n} of {} runs unfinished)", rows.len()),
    };
    let title = format!("{scene}: sweep of {}{unfinished}", definition.key);
    let path = out.join("fig1-deformation.svg");
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: PlotError| OutputError::new(&path, std::io::Error::other(e.message))
    };
    let spread = match packings {
        0 | 1 => String::new(),
        n => format!(", mean of {n} packings ± 1 s.d."),
    };
    line_chart(
        &path,
        &format!("{scene}: P(ε){spread}{unfinished}"),
        "strain ε (trailing mean over run.pressure_window)",
        "pressure (MPa, trailing mean)",
        &deformation,
        &bands,
    )
    .map_err(fail(&path))?;
    let (panels, legend) = energy_panels(&definition.key, energies);
    let columns = if panels.len() <= 4 { 2 } else { 3 };
    let path = out.join("fig2-energies.svg");
    grid(&path, &title, &panels, (columns, true), &legend).map_err(fail(&path))?;
    let waves = wave_lines(definition, rows, out);
    if !waves.is_empty() {
        let path = out.join("wave-peaks.svg");
        line_chart(
            &path,
            &format!("{scene}: each contact's peak force along the column{unfinished}"),
            "depth below the struck end (m)",
            "peak normal force (kN)",
            &waves,
            &[],
        )
        .map_err(fail(&path))?;
    }
    if png {
        crate::report::png::render_folder(out).map_err(fail(out))?;
    }
    Ok(())
}

/// The peak force against depth of each value's first member that followed a wave along a
/// column (`wave.csv`, [`crate::output::wave`]), labelled with the speed its `wave.json` gives.
fn wave_lines(definition: &Definition, rows: &[Row], out: &Path) -> Vec<Series> {
    let mut lines = Vec::new();
    for (k, value) in definition.values.iter().enumerate() {
        let Some((folder, columns)) = rows.iter().filter(|r| &r.value == value).find_map(|r| {
            let folder = out.join(r.folder());
            let columns = read_columns(&folder.join("wave.csv"), &["depth", "peak_force"]).ok()?;
            Some((folder, columns))
        }) else {
            continue;
        };
        let speed = std::fs::read_to_string(folder.join("wave.json"))
            .ok()
            .and_then(|text| serde_json::from_str::<Speeds>(&text).ok())
            .map_or_else(
                || ", no wave through the column's middle".to_string(),
                |s| format!(", {:.1} m/s", s.speed),
            );
        lines.push(Series {
            label: format!("{}{speed}", value_label(&definition.key, value)),
            colour: PALETTE[k % PALETTE.len()],
            width: 2,
            points: columns[0]
                .iter()
                .zip(&columns[1])
                .map(|(&d, &f)| (d, f * 1e-3))
                .collect(),
        });
    }
    lines
}

/// The panels of Fig. 2 and their one legend. In a sweep of `contact.p_pl` with the elastic law
/// among other values, as the paper's 2×2 of 4, 3, 2 and 1·10⁹ Pa, the elastic run is no panel
/// of its own: its E_k and E_d are drawn in grey in every other panel, for reference.
fn energy_panels(key: &str, energies: Vec<(String, Panel)>) -> (Vec<Panel>, Vec<Series>) {
    let elastic = |value: &str| {
        value
            .trim_matches('"')
            .parse::<f64>()
            .is_ok_and(f64::is_infinite)
    };
    let reference = (key == "contact.p_pl" && energies.len() > 2)
        .then(|| energies.iter().position(|(v, _)| elastic(v)))
        .flatten();
    // Every line any panel draws, once: a law with a dashpot adds E_visc to its panel only.
    let mut legend: Vec<Series> = Vec::new();
    for line in energies.iter().flat_map(|(_, p)| &p.lines) {
        if !legend.iter().any(|l| l.label == line.label) {
            legend.push(line.clone());
        }
    }
    let Some(reference) = reference else {
        return (energies.into_iter().map(|(_, p)| p).collect(), legend);
    };
    let grey = [150, 150, 150];
    let shown: Vec<Series> = energies[reference]
        .1
        .lines
        .iter()
        .filter(|l| l.label.starts_with("E_k ") || l.label.starts_with("E_d "))
        .map(|l| Series {
            label: format!("P_pl → ∞: {}", l.label),
            colour: grey,
            width: 1,
            points: l.points.clone(),
        })
        .collect();
    legend.push(Series {
        label: "P_pl → ∞: E_k and E_d, for reference".into(),
        colour: grey,
        width: 1,
        points: Vec::new(),
    });
    let panels = energies
        .into_iter()
        .enumerate()
        .filter(|(k, _)| *k != reference)
        .map(|(_, (_, mut panel))| {
            let mut lines = shown.clone();
            lines.append(&mut panel.lines);
            panel.lines = lines;
            panel
        })
        .collect();
    (panels, legend)
}

/// A curve's points (x, y).
type Curve = Vec<(f64, f64)>;

/// The points `(x, y·10⁻⁶)` of two columns (a pressure in MPa against a strain).
fn pairs_of(x: &[f64], y: &[f64]) -> Curve {
    x.iter().zip(y).map(|(&a, &b)| (a, b * 1e-6)).collect()
}

/// The mean curve of the runs' columns `x` and `y` (a pressure, drawn in MPa), row by row over
/// the rows all runs have, and with two runs or more its band: the outline of the mean ± one
/// standard deviation of `y`.
fn mean_curve(runs: &[Vec<Vec<f64>>], x: usize, y: usize) -> (Curve, Option<Curve>) {
    let length = runs
        .iter()
        .map(|r| r[x].len().min(r[y].len()))
        .min()
        .unwrap_or(0);
    let mut mean = Vec::with_capacity(length);
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    for row in 0..length {
        let xs: Vec<f64> = runs.iter().map(|r| r[x][row]).collect();
        let ys: Vec<f64> = runs.iter().map(|r| r[y][row] * 1e-6).collect();
        let (Some(mx), _) = mean_and_std(&xs) else {
            continue;
        };
        let (Some(my), spread) = mean_and_std(&ys) else {
            continue;
        };
        mean.push((mx, my));
        if let Some(sd) = spread {
            upper.push((mx, my + sd));
            lower.push((mx, my - sd));
        }
    }
    let band = (runs.len() > 1).then(|| {
        lower.reverse();
        upper.extend(lower);
        upper
    });
    (mean, band)
}

/// The legend's name of a swept value: `P_pl = 4·10⁹ Pa` and `P_pl → ∞` for the plasticity
/// limit, `KEY = VALUE` for any other key.
fn value_label(key: &str, value: &str) -> String {
    if key != "contact.p_pl" {
        return format!("{key} = {value}");
    }
    let text = value.trim_matches('"');
    match text.parse::<f64>() {
        Ok(p) if p.is_infinite() => "P_pl → ∞".into(),
        Ok(p) if p > 0.0 => format!("P_pl = {} Pa", powers_of_ten(p)),
        _ => format!("P_pl = {text}"),
    }
}

/// `4·10⁹`, `10⁹`, `2.5·10⁸`: a positive number as a mantissa and a power of ten.
fn powers_of_ten(value: f64) -> String {
    let exponent = value.log10().floor() as i32;
    let mantissa = value / 10f64.powi(exponent);
    let mantissa = (mantissa * 1e6).round() / 1e6;
    let superscript: String = exponent
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹']
                [d.to_digit(10).unwrap_or(0) as usize],
        })
        .collect();
    if mantissa == 1.0 {
        format!("10{superscript}")
    } else {
        format!("{mantissa}·10{superscript}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plasticity_limit_reads_as_a_pressure() {
        assert_eq!(value_label("contact.p_pl", "inf"), "P_pl → ∞");
        assert_eq!(value_label("contact.p_pl", "4e9"), "P_pl = 4·10⁹ Pa");
        assert_eq!(value_label("contact.p_pl", "1e9"), "P_pl = 10⁹ Pa");
        assert_eq!(value_label("contact.p_pl", "2.5e8"), "P_pl = 2.5·10⁸ Pa");
        assert_eq!(value_label("run.dt", "1e-7"), "run.dt = 1e-7");
    }

    #[test]
    fn the_mean_curve_and_its_band() {
        let run = |p: f64| vec![vec![0.0, 0.1], vec![0.0, p * 1e6]];
        let (mean, band) = mean_curve(&[run(1.0), run(3.0)], 0, 1);
        assert_eq!(mean, vec![(0.0, 0.0), (0.1, 2.0)]);
        let sd = 2f64.sqrt();
        assert_eq!(
            band.unwrap(),
            vec![(0.0, 0.0), (0.1, 2.0 + sd), (0.1, 2.0 - sd), (0.0, 0.0)]
        );
        assert_eq!(mean_curve(&[run(1.0)], 0, 1).1, None);
    }
}
