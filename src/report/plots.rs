//! SVG figures of a run, drawn from the rows of `timeseries.csv`:
//! `deformation.svg`, the deformation diagram P(ε) (the paper's Fig. 1) with the applied
//! pressure f(t)/(W·2r) against the same strain, and `energies.svg`, the ledger against time
//! (the paper's Fig. 2).

use std::path::Path;

use plotters::prelude::*;

use crate::harness::record::Row;

/// A figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PlotError {
    /// The file.
    pub path: String,
    /// Why.
    pub message: String,
}

const SIZE: (u32, u32) = (900, 600);

fn range(values: impl Iterator<Item = f64> + Clone) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        1.0_f64.max(hi.abs()) * 0.1
    };
    (lo - pad)..(hi + pad)
}

/// One line of a figure.
struct Line<'a> {
    label: &'a str,
    colour: RGBColor,
    width: u32,
    points: Vec<(f64, f64)>,
}

fn draw(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let xs = lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
    let ys = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(range(xs), range(ys))
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| fail(&e))?;
    for line in lines {
        let style = line.colour.stroke_width(line.width);
        chart
            .draw_series(LineSeries::new(line.points.iter().copied(), style))
            .map_err(|e| fail(&e))?
            .label(line.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))
}

/// `deformation.svg`: P(ε) of the elements on the piston and the applied pressure, in MPa.
pub fn deformation_diagram(rows: &[Row], path: &Path, title: &str) -> Result<(), PlotError> {
    let series = |f: fn(&Row) -> f64| rows.iter().map(|r| (r.strain, f(r) * 1e-6)).collect();
    draw(
        path,
        title,
        "strain ε",
        "pressure (MPa)",
        &[
            Line {
                label: "P: elements on the piston",
                colour: RGBColor(31, 119, 180),
                width: 2,
                points: series(|r| r.pressure),
            },
            Line {
                label: "applied f(t)/(W·2r)",
                colour: RGBColor(214, 39, 40),
                width: 2,
                points: series(|r| r.applied_pressure),
            },
        ],
    )
}

/// `energies.svg`: every energy of the ledger against time (ms).
pub fn energies(rows: &[Row], path: &Path, title: &str) -> Result<(), PlotError> {
    // W_ext first and wide, E total over it: where the balance holds only E total shows.
    type Column = (&'static str, RGBColor, fn(&Row) -> f64);
    let columns: [Column; 8] = [
        ("W_ext (work of the drive)", RGBColor(190, 190, 190), |r| {
            r.external_work
        }),
        ("E total", RGBColor(0, 0, 0), |r| r.total),
        ("E_k kinetic", RGBColor(31, 119, 180), |r| r.kinetic),
        ("E_r rotational", RGBColor(255, 127, 14), |r| r.rotational),
        ("E_p potential", RGBColor(44, 160, 44), |r| r.potential),
        ("E_pl plastic", RGBColor(214, 39, 40), |r| r.plastic),
        ("E_d friction", RGBColor(148, 103, 189), |r| r.friction),
        ("E_pis piston", RGBColor(140, 86, 75), |r| r.piston),
    ];
    let lines: Vec<Line> = columns
        .iter()
        .enumerate()
        .map(|(k, &(label, colour, f))| Line {
            label,
            colour,
            width: if k == 0 { 6 } else { 2 },
            points: rows.iter().map(|r| (r.t * 1e3, f(r))).collect(),
        })
        .collect();
    draw(path, title, "time (ms)", "energy (J)", &lines)
}
