//! The paper's trends, checked on a sweep of `contact.p_pl`: as P_pl falls,
//!
//! 1. the residual strain grows;
//! 2. the maximum of P(ε) shifts to larger strain;
//! 3. E_pl grows and E_d falls;
//! 4. E_k hardly changes (by less than a tenth from the largest P_pl to the smallest);
//! 5. the total energy grows (E_total = E_0 + W_ext, the packing starting at rest: W_ext).
//!
//! Each figure is taken as its mean over the completed runs of a value, the values ordered by
//! falling P_pl. A trend is read three ways, each stated on its own:
//!
//! * **on the means**: the whole change, first value to last, goes the stated way and no step
//!   from one value to the next goes against it by more than the step's spread (the sum of the
//!   two values' standard deviations; none with one run, when any step against it breaks the
//!   trend); `monotonic` says whether every step goes the stated way;
//! * **against the spread between packings**: with several runs at both ends, whether the whole
//!   change exceeds the sum of the ends' standard deviations;
//! * **packing by packing** ([`Paired`]): each packing runs at every value, so the change is
//!   measured on each, free of the spread between packings, and tested by the paired t-test and
//!   the sign test ([`super::statistics`]). It holds when the mean difference goes the stated
//!   way with p < 0.05 by the t-test ("hardly changes": the mean difference within a tenth of
//!   the first value).
//!
//! `change` is always the last mean minus the first, `relative_change` that over the first
//! mean's size. The peak shift is read on the averaged signal (`strain_at_peak_avg`), the one
//! Fig. 1 draws. An interrupted sweep is not read (`trends.md` says so).

use serde::{Deserialize, Serialize};

use super::statistics::{mean_and_std, paired_t, sign_test};
use super::sweep::{figure_index, Row};

/// One figure at one value.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Point {
    /// The value of P_pl, as given.
    pub value: String,
    /// Mean over the completed runs.
    pub mean: f64,
    /// Sample standard deviation; `None` for one run.
    pub std: Option<f64>,
    /// The completed runs behind the mean.
    pub runs: usize,
}

/// One trend and its verdict: it holds when it holds on each of its figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trend {
    /// What the paper says.
    pub trend: String,
    /// Whether it holds on the means.
    pub holds: bool,
    /// Whether it holds packing by packing, on every figure; `None` where a figure has fewer
    /// than two packings completed at both ends.
    pub holds_paired: Option<bool>,
    /// The figures it is read on.
    pub figures: Vec<Reading>,
}

/// One figure of a trend.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Reading {
    /// The figure (a column of `sweep.csv`).
    pub figure: String,
    /// Whether the figure moves the stated way, on the means.
    pub holds: bool,
    /// Whether every step from one value to the next goes the stated way ("hardly changes":
    /// every value within a tenth of the first).
    pub monotonic: bool,
    /// The figure at every value, by falling P_pl.
    pub points: Vec<Point>,
    /// Last mean minus first.
    pub change: f64,
    /// `change` over the first mean's size; `None` when the first mean is 0.
    pub relative_change: Option<f64>,
    /// With several runs at both ends: whether |change| exceeds the spread; `None` when either
    /// end has one run (one seed, or the other runs stopped).
    pub exceeds_spread: Option<bool>,
    /// The change packing by packing; `None` with fewer than two packings completed at both
    /// ends.
    pub paired: Option<Paired>,
}

/// The change from the first value to the last on each packing (seed). Every value of a sweep
/// runs on the same packings, so each difference is free of the spread between packings that
/// [`Reading::exceeds_spread`] compares the change with: the evidence of a trend is how many
/// packings move the stated way, and the mean difference against its own spread.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// Packings completed at both ends.
    pub packings: usize,
    /// Of those, the packings whose difference goes the stated way ("hardly changes": by less
    /// than a tenth of the first value).
    pub in_direction: usize,
    /// Mean of the differences, last value minus first.
    pub mean: f64,
    /// Their sample standard deviation.
    pub std: f64,
    /// The mean's standard error, `std/√packings`.
    pub standard_error: f64,
    /// The paired t statistic, `mean/standard_error`.
    pub t: f64,
    /// Its two-sided p-value (Student, `packings − 1` degrees of freedom).
    pub p_value: f64,
    /// The two-sided p-value of the sign test on `in_direction` of `packings`.
    pub sign_p_value: f64,
    /// Whether the trend holds packing by packing: the mean difference the stated way with
    /// `p_value` below 0.05 ("hardly changes": |mean| within a tenth of the first value).
    pub holds: bool,
}

#[derive(Clone, Copy)]
enum Direction {
    Grows,
    Falls,
    Steady,
}

/// The trends of the rows of a `contact.p_pl` sweep over `values`; `None` when fewer than two
/// values completed.
pub fn trends(values: &[String], rows: &[Row]) -> Option<Vec<Trend>> {
    let mut order: Vec<(f64, &String)> = values
        .iter()
        .filter_map(|v| v.trim_matches('"').parse::<f64>().ok().map(|p| (p, v)))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let points = |figure: &str| -> Vec<Point> {
        let k = figure_index(figure).expect("a sweep figure");
        order
            .iter()
            .filter_map(|(_, value)| {
                let samples: Vec<f64> = rows
                    .iter()
                    .filter(|r| &r.value == *value && r.completed())
                    .filter_map(|r| r.figure(k))
                    .collect();
                let (mean, std) = mean_and_std(&samples);
                Some(Point {
                    value: (*value).clone(),
                    mean: mean?,
                    std,
                    runs: samples.len(),
                })
            })
            .collect()
    };
    // Between the first and the last value with completed runs, the ends of the means' reading.
    let paired = |figure: &str, direction: Direction, first: &String, last: &String| {
        let k = figure_index(figure)?;
        let at = |value: &String, seed: u64| {
            rows.iter()
                .find(|r| &r.value == value && r.seed == seed && r.completed())
                .and_then(|r| r.figure(k))
        };
        let ends: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| &r.value == first)
            .filter_map(|r| Some((at(first, r.seed)?, at(last, r.seed)?)))
            .collect();
        if ends.len() < 2 {
            return None;
        }
        let differences: Vec<f64> = ends.iter().map(|(a, b)| b - a).collect();
        let in_direction = ends
            .iter()
            .filter(|(a, b)| match direction {
                Direction::Grows => b > a,
                Direction::Falls => b < a,
                Direction::Steady => ((b - a) / a).abs() < 0.1,
            })
            .count();
        let (mean, std) = mean_and_std(&differences);
        let (mean, std) = (mean?, std?);
        let (t, p_value) = paired_t(&differences)?;
        let first_mean = ends.iter().map(|(a, _)| a).sum::<f64>() / ends.len() as f64;
        let holds = match direction {
            Direction::Grows => mean > 0.0 && p_value < 0.05,
            Direction::Falls => mean < 0.0 && p_value < 0.05,
            Direction::Steady => mean.abs() < 0.1 * first_mean.abs(),
        };
        Some(Paired {
            packings: ends.len(),
            in_direction,
            mean,
            std,
            standard_error: std / (ends.len() as f64).sqrt(),
            t,
            p_value,
            sign_p_value: sign_test(in_direction, ends.len()),
            holds,
        })
    };
    let judge = |figure: &str, direction: Direction| -> Option<Reading> {
        let points = points(figure);
        let (first, last) = (points.first()?, points.last()?);
        if points.len() < 2 {
            return None;
        }
        // How far each step goes against the stated direction, beyond its spread (a lone
        // run has none to allow for).
        let spread = |p: &Point| p.std.unwrap_or(0.0);
        let against = |sign: f64| {
            points
                .windows(2)
                .any(|w| sign * (w[0].mean - w[1].mean) > spread(&w[0]) + spread(&w[1]))
        };
        let whole = last.mean - first.mean;
        let relative_change = (first.mean != 0.0).then(|| whole / first.mean.abs());
        let steps = |sign: f64| {
            points
                .windows(2)
                .all(|w| sign * (w[1].mean - w[0].mean) > 0.0)
        };
        let (holds, monotonic) = match direction {
            Direction::Grows => (whole > 0.0 && !against(1.0), steps(1.0)),
            Direction::Falls => (whole < 0.0 && !against(-1.0), steps(-1.0)),
            Direction::Steady => {
                let near = |p: &Point| ((p.mean - first.mean) / first.mean).abs() < 0.1;
                let small = relative_change.is_some_and(|r| r.abs() < 0.1);
                (small, points.iter().all(near))
            }
        };
        Some(Reading {
            figure: figure.to_string(),
            holds,
            monotonic,
            exceeds_spread: first.std.zip(last.std).map(|(a, b)| whole.abs() > a + b),
            paired: paired(figure, direction, &first.value, &last.value),
            points,
            change: whole,
            relative_change,
        })
    };
    let trend = |trend: &str, figures: Vec<Option<Reading>>| -> Option<Trend> {
        let figures: Vec<Reading> = figures.into_iter().collect::<Option<_>>()?;
        Some(Trend {
            trend: trend.to_string(),
            holds: figures.iter().all(|f| f.holds),
            holds_paired: figures
                .iter()
                .map(|f| f.paired.as_ref().map(|p| p.holds))
                .collect::<Option<Vec<bool>>>()
                .map(|each| each.iter().all(|h| *h)),
            figures,
        })
    };
    [
        trend(
            "the residual strain grows",
            vec![judge("residual_strain", Direction::Grows)],
        ),
        trend(
            "the maximum of P(ε) shifts to larger strain",
            vec![judge("strain_at_peak_avg", Direction::Grows)],
        ),
        trend(
            "E_pl grows and E_d falls",
            vec![
                judge("E_pl", Direction::Grows),
                judge("E_d", Direction::Falls),
            ],
        ),
        trend("E_k hardly changes", vec![judge("E_k", Direction::Steady)]),
        trend(
            "the total energy grows",
            vec![judge("W_ext", Direction::Grows)],
        ),
    ]
    .into_iter()
    .collect()
}

/// The columns of the trends' table (`trends.md`, and a sweep's report).
pub const COLUMNS: [&str; 8] = [
    "trend",
    "figure",
    "on the means",
    "monotonic",
    "values (mean ± std)",
    "change (relative)",
    "exceeds the seed spread",
    "packing by packing",
];

/// What the table's readings mean: each a term and its definition.
pub const READINGS: [(&str, &str); 2] = [
    (
        "On the means",
        "the change goes the stated way and no step between values goes against it by more \
         than the two values' standard deviations.",
    ),
    (
        "Packing by packing",
        "each packing runs at every P_pl; Δ is the last value minus the first on each packing, \
         its mean ± standard error, and the trend holds when Δ goes the stated way with p < 0.05 \
         by the paired t-test (\"hardly changes\": |Δ| within a tenth of the first value). The \
         sign test assumes nothing of the differences' distribution but cannot go below \
         2/2ⁿ on n packings (1/8 on four).",
    ),
];

/// One line of the table: a trend read on one of its figures, cell by cell under [`COLUMNS`].
pub struct Line {
    /// The cells, as text.
    pub cells: [String; 8],
    /// The verdict packing by packing that the last cell opens with, when there is one.
    pub paired_verdict: Option<&'static str>,
}

/// The table's lines: one per trend and figure.
pub fn lines(trends: &[Trend]) -> Vec<Line> {
    let verdict = |holds: bool| if holds { "holds" } else { "does not hold" };
    let mut lines = Vec::new();
    for t in trends {
        for f in &t.figures {
            let values: Vec<String> = f
                .points
                .iter()
                .map(|p| match p.std {
                    Some(std) => format!("{}: {:.4e} ± {std:.1e}", p.value, p.mean),
                    None => format!("{}: {:.4e} (one run)", p.value, p.mean),
                })
                .collect();
            let spread = match f.exceeds_spread {
                Some(true) => "yes",
                Some(false) => "no",
                None => "one run at an end",
            };
            let paired = match &f.paired {
                Some(p) => format!(
                    "{}: {} of {} the stated way (sign test p = {:.3}); Δ = {:.4e} ± {:.1e} \
                     (standard error), t = {:.2}, p = {:.2e}",
                    verdict(p.holds),
                    p.in_direction,
                    p.packings,
                    p.sign_p_value,
                    p.mean,
                    p.standard_error,
                    p.t,
                    p.p_value
                ),
                None => "fewer than two packings completed at both ends".into(),
            };
            let relative = f
                .relative_change
                .map_or("from 0".into(), |r| format!("{:+.1} %", 100.0 * r));
            lines.push(Line {
                cells: [
                    t.trend.clone(),
                    f.figure.clone(),
                    verdict(f.holds).into(),
                    if f.monotonic { "yes" } else { "no" }.into(),
                    values.join("; "),
                    format!("{:.4e} ({relative})", f.change),
                    spread.into(),
                    paired,
                ],
                paired_verdict: f.paired.as_ref().map(|p| verdict(p.holds)),
            });
        }
    }
    lines
}

/// `trends.md`: the table of [`lines`], then what its readings mean.
pub fn markdown(trends: &[Trend]) -> String {
    let mut text = format!(
        "# The paper's trends as P_pl falls\n\n| {} |\n|{}\n",
        COLUMNS.join(" | "),
        "---|".repeat(COLUMNS.len())
    );
    for line in lines(trends) {
        let mut cells = line.cells;
        cells[1] = format!("`{}`", cells[1]);
        if let Some(verdict) = line.paired_verdict {
            cells[7] = format!("**{verdict}**{}", &cells[7][verdict.len()..]);
        }
        text.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    let readings: Vec<String> = READINGS
        .iter()
        .map(|(term, meaning)| format!("*{term}*: {meaning}"))
        .collect();
    text.push_str(&format!("\n{}\n", readings.join(" ")));
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::sweep::{figures, Measured, Provenance};

    /// A completed row of `value` and `seed` whose figures are all `x`.
    fn row(value: &str, seed: u64, x: f64) -> Row {
        Row {
            value: value.to_string(),
            seed,
            stop_reason: "completed".into(),
            measured: Some(Measured {
                figures: vec![x; figures().len()],
                wall_seconds: x,
                particle_steps_per_second: x,
            }),
            provenance: Provenance {
                version: "0.1.0".into(),
                commit: None,
                scene_hash: String::new(),
            },
            folder: Some(format!("p_pl={value}-seed{seed}")),
        }
    }

    #[test]
    fn a_change_within_the_packings_spread_is_seen_packing_by_packing() {
        // Packings far apart (10, 20, 30) that each grow by 1 to 2 from P_pl = inf to 1e9: the
        // change (1.5) is far inside the spread of the ends (10 + 10), yet every packing grows.
        let values = ["inf".to_string(), "1e9".to_string()];
        let rows = vec![
            row("inf", 1, 10.0),
            row("inf", 2, 20.0),
            row("inf", 3, 30.0),
            row("1e9", 1, 11.0),
            row("1e9", 2, 21.5),
            row("1e9", 3, 32.0),
        ];
        let trends = trends(&values, &rows).unwrap();
        let residual = &trends[0].figures[0];
        assert_eq!(residual.figure, "residual_strain");
        assert_eq!(residual.exceeds_spread, Some(false));
        let paired = residual.paired.as_ref().unwrap();
        assert_eq!((paired.packings, paired.in_direction), (3, 3));
        assert!((paired.mean - 1.5).abs() < 1e-12);
        assert!((paired.std - 0.5).abs() < 1e-12);
        // t = 1.5/(0.5/√3) = 3√3 on two degrees of freedom: p = 1 − t/√(2 + t²) = 0.0351.
        let t = 3.0 * 3f64.sqrt();
        assert!((paired.standard_error - 0.5 / 3f64.sqrt()).abs() < 1e-12);
        assert!((paired.t - t).abs() < 1e-9);
        assert!((paired.p_value - (1.0 - t / (2.0 + t * t).sqrt())).abs() < 1e-9);
        assert_eq!(paired.sign_p_value, 0.25);
        assert!(paired.holds && residual.holds && residual.monotonic);
        assert!((residual.relative_change.unwrap() - 1.5 / 20.0).abs() < 1e-12);
        assert_eq!(trends[0].holds_paired, Some(true));
        // E_d is read as falling: no packing goes that way.
        let dissipation = &trends[2].figures[1];
        assert_eq!(dissipation.figure, "E_d");
        let falling = dissipation.paired.as_ref().unwrap();
        assert_eq!(falling.in_direction, 0);
        assert!(!falling.holds && !dissipation.monotonic);
        assert_eq!(trends[2].holds_paired, Some(false));
        // The peak shift is read on the averaged signal.
        assert_eq!(trends[1].figures[0].figure, "strain_at_peak_avg");
    }

    #[test]
    fn one_packing_gives_no_paired_reading() {
        let values = ["inf".to_string(), "1e9".to_string()];
        let rows = vec![row("inf", 1, 10.0), row("1e9", 1, 11.0)];
        let trends = trends(&values, &rows).unwrap();
        assert!(trends
            .iter()
            .flat_map(|t| &t.figures)
            .all(|f| f.paired.is_none()));
    }
}
