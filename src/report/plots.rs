//! SVG line charts of plain series: each a label, a colour, a line width and its points. The
//! harness turns a run's rows into series (the deformation diagram P(ε), the paper's Fig. 1, and
//! the energy ledger against time, Fig. 2); this module knows nothing of runs.

use std::path::Path;

use plotters::prelude::*;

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

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Its entry in the legend.
    pub label: String,
    /// Red, green, blue.
    pub colour: [u8; 3],
    /// Line width (px).
    pub width: u32,
    /// The points (x, y), drawn in order.
    pub points: Vec<(f64, f64)>,
}

/// A palette for series that have no colour of their own, by position.
pub const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// The axes and labels of one chart.
struct Axes<'a> {
    caption: &'a str,
    caption_size: u32,
    x_label: &'a str,
    y_label: &'a str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
}

fn draw_on(area: &Area, axes: &Axes, lines: &[Series]) -> Result<(), String> {
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, ("sans-serif", axes.caption_size))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(axes.x.clone(), axes.y.clone())
        .map_err(|e| text(&e))?;
    chart
        .configure_mesh()
        .x_desc(axes.x_label)
        .y_desc(axes.y_label)
        .draw()
        .map_err(|e| text(&e))?;
    for line in lines {
        let [red, green, blue] = line.colour;
        let style = RGBColor(red, green, blue).stroke_width(line.width);
        chart
            .draw_series(LineSeries::new(line.points.iter().copied(), style))
            .map_err(|e| text(&e))?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| text(&e))?;
    Ok(())
}

fn ranges(lines: &[&Series]) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let xs = lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
    let ys = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    (range(xs), range(ys))
}

/// Draws `lines` on common axes into the SVG file `path`, the legend in the upper left.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Series],
) -> Result<(), PlotError> {
    let fail = |message: String| PlotError {
        path: path.display().to_string(),
        message,
    };
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let (x, y) = ranges(&lines.iter().collect::<Vec<_>>());
    let axes = Axes {
        caption: title,
        caption_size: 22,
        x_label,
        y_label,
        x,
        y,
    };
    draw_on(&root, &axes, lines).map_err(fail)?;
    root.present().map_err(|e| fail(e.to_string()))
}

/// One chart of a grid: a caption, axis labels and its lines.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Above the chart.
    pub caption: String,
    /// Under the x axis.
    pub x_label: String,
    /// Beside the y axis.
    pub y_label: String,
    /// The lines.
    pub lines: Vec<Series>,
}

/// Draws the panels in a grid under `title`; with `same_axes` every panel gets the ranges of all
/// their lines together, else each its own.
pub fn grid(path: &Path, title: &str, panels: &[Panel], same_axes: bool) -> Result<(), PlotError> {
    let fail = |message: String| PlotError {
        path: path.display().to_string(),
        message,
    };
    let columns = (panels.len() as f64).sqrt().ceil().max(1.0) as usize;
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (
        SIZE.0 * columns as u32 * 3 / 4,
        SIZE.1 * rows as u32 * 3 / 4 + 40,
    );
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 24))
        .map_err(|e| fail(e.to_string()))?;
    let all: Vec<&Series> = panels.iter().flat_map(|p| &p.lines).collect();
    let shared = ranges(&all);
    for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
        let (x, y) = if same_axes {
            shared.clone()
        } else {
            ranges(&panel.lines.iter().collect::<Vec<_>>())
        };
        let axes = Axes {
            caption: &panel.caption,
            caption_size: 18,
            x_label: &panel.x_label,
            y_label: &panel.y_label,
            x,
            y,
        };
        draw_on(area, &axes, &panel.lines).map_err(fail)?;
    }
    root.present().map_err(|e| fail(e.to_string()))
}

/// A straight segment from `from` to `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// One end (m).
    pub from: (f64, f64),
    /// The other end (m).
    pub to: (f64, f64),
    /// Line width (px).
    pub width: u32,
    /// Red, green, blue.
    pub colour: [u8; 3],
}

/// Draws segments in the region `x` × `y` (m) at equal scales, with `legend` entries (label,
/// colour) under the title.
pub fn segments(
    path: &Path,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    segments: &[Segment],
    legend: &[(&str, [u8; 3])],
) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let aspect = (y.end - y.start) / (x.end - x.start);
    let width = 1000u32;
    let height = ((f64::from(width) * aspect) as u32 + 100).clamp(200, 4000);
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(|e| fail(&e))?;
    for s in segments {
        let [red, green, blue] = s.colour;
        let style = RGBColor(red, green, blue).stroke_width(s.width);
        chart
            .draw_series(std::iter::once(PathElement::new(vec![s.from, s.to], style)))
            .map_err(|e| fail(&e))?;
    }
    for &(label, [red, green, blue]) in legend {
        let style = RGBColor(red, green, blue).stroke_width(3);
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(|e| fail(&e))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    if !legend.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}
