//! SVG line charts of plain series: each a label, a colour, a line width and its points. The
//! run and its studies turn a run's rows into series (the deformation diagram P(ε), the paper's Fig. 1, and
//! the energy ledger against time, Fig. 2); this module knows nothing of runs.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// A shaded region of a chart: the polygon through `points`, in a light tint of `colour` (the
/// spread of a mean curve).
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// Red, green, blue of the line it belongs to.
    pub colour: [u8; 3],
    /// The outline (x, y), closed back to the first point.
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

/// Writes a drawn chart to `path`, whole or not at all (a full disk leaves no torn SVG).
fn save(path: &Path, svg: &str) -> Result<(), PlotError> {
    super::whole::write_whole(path, svg.as_bytes()).map_err(|(path, e)| PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The font size (px) of a title in `width` pixels: `largest`, or smaller for a long one, so
/// that it fits (a sans-serif letter is about 0.55 of its size wide).
fn title_size(title: &str, width: u32, largest: u32) -> u32 {
    let letters = title.chars().count().max(1) as u32;
    (width * 9 / (5 * letters)).clamp(12, largest)
}

/// The axes and labels of one chart.
struct Axes<'a> {
    caption: &'a str,
    caption_size: u32,
    /// Of the tick labels and the axis descriptions.
    label_size: u32,
    /// Whether the chart draws its own legend.
    legend: bool,
    x_label: &'a str,
    y_label: &'a str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
}

fn draw_on(
    area: &Area,
    axes: &Axes,
    lines: &[Series],
    bands: &[Band],
    marks: &[Mark],
) -> Result<(), String> {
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
        .label_style(("sans-serif", axes.label_size))
        .axis_desc_style(("sans-serif", axes.label_size))
        .draw()
        .map_err(|e| text(&e))?;
    for band in bands {
        let [red, green, blue] = band.colour;
        let fill = RGBColor(red, green, blue).mix(0.22).filled();
        chart
            .draw_series(std::iter::once(Polygon::new(band.points.clone(), fill)))
            .map_err(|e| text(&e))?;
    }
    for line in lines {
        let [red, green, blue] = line.colour;
        let style = RGBColor(red, green, blue).stroke_width(line.width);
        chart
            .draw_series(LineSeries::new(line.points.iter().copied(), style))
            .map_err(|e| text(&e))?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    for mark in marks {
        let [red, green, blue] = mark.colour;
        let colour = RGBColor(red, green, blue);
        chart
            .draw_series(std::iter::once(Circle::new(mark.at, 5, colour.filled())))
            .map_err(|e| text(&e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                mark.text.clone(),
                mark.at,
                ("sans-serif", axes.label_size)
                    .into_font()
                    .color(&colour)
                    .pos(Pos::new(HPos::Left, VPos::Bottom)),
            )))
            .map_err(|e| text(&e))?;
    }
    if !axes.legend {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(emptiest_corner(lines, &axes.x, &axes.y).position())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| text(&e))?;
    Ok(())
}

/// A corner of a chart, where its legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Corner {
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
}

impl Corner {
    /// In the order a tie is broken.
    const ALL: [Corner; 4] = [
        Corner::UpperLeft,
        Corner::UpperRight,
        Corner::LowerLeft,
        Corner::LowerRight,
    ];

    /// Whether the point `(u, v)`, in fractions of the axes' ranges, lies in the box of this
    /// corner that a legend of a few entries covers (two fifths of each axis).
    fn holds(self, u: f64, v: f64) -> bool {
        let (right, upper) = match self {
            Corner::UpperLeft => (false, true),
            Corner::UpperRight => (true, true),
            Corner::LowerLeft => (false, false),
            Corner::LowerRight => (true, false),
        };
        let inside = |t: f64, high: bool| if high { t > 0.6 } else { t < 0.4 };
        inside(u, right) && inside(v, upper)
    }

    fn position(self) -> SeriesLabelPosition {
        match self {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
        }
    }
}

/// The points of `line` and eight points along each of its segments.
fn traced(line: &Series) -> impl Iterator<Item = (f64, f64)> + '_ {
    const STEPS: usize = 8;
    let segments = line.points.windows(2).flat_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (0..STEPS).map(move |s| {
            let t = s as f64 / STEPS as f64;
            (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
        })
    });
    segments.chain(line.points.last().copied())
}

/// The corner whose legend box the lines cross least (the upper left first on a tie), each
/// line taken as [`traced`].
fn emptiest_corner(lines: &[Series], x: &std::ops::Range<f64>, y: &std::ops::Range<f64>) -> Corner {
    let points: Vec<(f64, f64)> = lines
        .iter()
        .flat_map(traced)
        .map(|(px, py)| {
            (
                (px - x.start) / (x.end - x.start),
                (py - y.start) / (y.end - y.start),
            )
        })
        .collect();
    let crossings = |corner: &Corner| points.iter().filter(|&&(u, v)| corner.holds(u, v)).count();
    Corner::ALL
        .into_iter()
        .min_by_key(crossings)
        .unwrap_or(Corner::UpperLeft)
}

fn ranges(lines: &[&Series]) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let xs = lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
    let ys = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    (range(xs), range(ys))
}

/// Draws `lines` over `bands` on common axes into the SVG file `path`, the legend in the corner
/// the lines cross least.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Series],
    bands: &[Band],
) -> Result<(), PlotError> {
    let fail = |message: String| PlotError {
        path: path.display().to_string(),
        message,
    };
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let outlines: Vec<Series> = bands
        .iter()
        .map(|b| Series {
            label: String::new(),
            colour: b.colour,
            width: 0,
            points: b.points.clone(),
        })
        .collect();
    let (x, y) = ranges(&lines.iter().chain(&outlines).collect::<Vec<_>>());
    let axes = Axes {
        caption: title,
        caption_size: title_size(title, SIZE.0, 22),
        label_size: 12,
        legend: true,
        x_label,
        y_label,
        x,
        y,
    };
    draw_on(&root, &axes, lines, bands, &[]).map_err(fail)?;
    root.present().map_err(|e| fail(e.to_string()))?;
    drop(root);
    save(path, &svg)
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
    /// Labelled points over the lines.
    pub marks: Vec<Mark>,
}

/// A point of a chart drawn as a dot with a label to its upper right (a trade-off run's dt
/// factor).
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// The point (x, y).
    pub at: (f64, f64),
    /// Red, green, blue of the dot and its label.
    pub colour: [u8; 3],
    /// The label.
    pub text: String,
}

/// Draws the panels in a grid of `columns` under `title`, with `same_axes` on the axes of all
/// their lines together, else each on its own, with one legend under the grid for `legend` (each
/// entry a line of the panels), in fonts that read at 1200 px wide.
pub fn grid(
    path: &Path,
    title: &str,
    panels: &[Panel],
    (columns, same_axes): (usize, bool),
    legend: &[Series],
) -> Result<(), PlotError> {
    let fail = |message: String| PlotError {
        path: path.display().to_string(),
        message,
    };
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    // As many entries to a row as their longest label leaves room for.
    let longest = legend
        .iter()
        .map(|l| l.label.chars().count())
        .max()
        .unwrap_or(0);
    let slot = 60 + 9 * longest as i32;
    let across = ((600 * columns as i32 - 40) / slot).clamp(1, 4) as usize;
    let legend_rows = legend.len().div_ceil(across).max(1) as u32;
    let legend_height = 30 * legend_rows + 20;
    let size = (600 * columns as u32, 420 * rows as u32 + 50 + legend_height);
    let mut svg = String::new();
    let canvas = SVGBackend::with_string(&mut svg, size).into_drawing_area();
    canvas.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let root = canvas
        .titled(title, ("sans-serif", title_size(title, size.0, 26)))
        .map_err(|e| fail(e.to_string()))?;
    let (charts, key) = root.split_vertically(root.dim_in_pixel().1 - legend_height);
    let all: Vec<&Series> = panels.iter().flat_map(|p| &p.lines).collect();
    let shared = ranges(&all);
    for (area, panel) in charts.split_evenly((rows, columns)).iter().zip(panels) {
        let (x, y) = if same_axes {
            shared.clone()
        } else {
            ranges(&panel.lines.iter().collect::<Vec<_>>())
        };
        let axes = Axes {
            caption: &panel.caption,
            caption_size: title_size(&panel.caption, 600, 22),
            label_size: 16,
            legend: false,
            x_label: &panel.x_label,
            y_label: &panel.y_label,
            x,
            y,
        };
        draw_on(area, &axes, &panel.lines, &[], &panel.marks).map_err(fail)?;
    }
    let slot = (size.0 as i32 - 40) / across as i32;
    for (k, line) in legend.iter().enumerate() {
        let (column, row) = ((k % across) as i32, (k / across) as i32);
        let (left, top) = (20 + column * slot, 10 + row * 30);
        let [red, green, blue] = line.colour;
        let style = RGBColor(red, green, blue).stroke_width(line.width.max(2));
        key.draw(&PathElement::new(
            vec![(left, top + 10), (left + 36, top + 10)],
            style,
        ))
        .map_err(|e| fail(e.to_string()))?;
        key.draw(&Text::new(
            line.label.clone(),
            (left + 44, top + 2),
            ("sans-serif", 16),
        ))
        .map_err(|e| fail(e.to_string()))?;
    }
    root.present().map_err(|e| fail(e.to_string()))?;
    drop((charts, key, root, canvas));
    save(path, &svg)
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
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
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
    root.present().map_err(|e| fail(&e))?;
    drop((chart, root));
    save(path, &svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(points: &[(f64, f64)]) -> Series {
        Series {
            label: "line".into(),
            colour: PALETTE[0],
            width: 1,
            points: points.to_vec(),
        }
    }

    #[test]
    fn the_legend_goes_where_the_lines_are_not() {
        let unit = (0.0..1.0, 0.0..1.0);
        let corner = |lines: &[Series]| emptiest_corner(lines, &unit.0, &unit.1);
        // A falling front, as of deviation against wall time: the upper left is crossed.
        let falling = line(&[(0.0, 1.0), (0.5, 0.3), (1.0, 0.0)]);
        assert_eq!(corner(std::slice::from_ref(&falling)), Corner::UpperRight);
        // A rising curve leaves the upper left free, which wins its tie with the lower right.
        let rising = line(&[(0.0, 0.0), (1.0, 1.0)]);
        assert_eq!(corner(&[rising]), Corner::UpperLeft);
        // Two points outside every corner's box, but their segment crosses the upper left.
        let sparse = line(&[(0.5, 1.0), (0.0, 0.5)]);
        assert_eq!(corner(&[sparse]), Corner::UpperRight);
        assert_eq!(corner(&[]), Corner::UpperLeft);
    }
}
