//! The paper's trends, checked on a sweep of `contact.p_pl`: as P_pl falls,
//!
//! 1. the residual strain grows;
//! 2. the maximum of P(ε) shifts to larger strain;
//! 3. E_pl grows and E_d falls;
//! 4. E_k hardly changes (by less than a tenth from the largest P_pl to the smallest);
//! 5. the total energy grows (E_total = E_0 + W_ext, the packing starting at rest: W_ext).
//!
//! Each figure is taken as its mean over the completed runs of a value, the values ordered by
//! falling P_pl. A monotone trend "holds" when the whole change, first value to last, goes the
//! stated way and no step from one value to the next goes against it by more than the step's
//! spread (the sum of the two values' standard deviations; 0 with one seed, when any step
//! against it breaks the trend). With several completed runs at both ends the report also says
//! whether the whole change exceeds the spread of its ends, i.e. whether it is larger than what
//! chaos alone moves between packings. Each packing runs at every value, so the report also
//! gives the change packing by packing ([`Paired`]): on how many packings it goes the stated way,
//! and the mean difference with its spread. An interrupted sweep is not read (`trends.md` says
//! so).

use serde::Serialize;

use super::sweep::{figure_index, mean_and_std, Row};

/// One figure at one value.
#[derive(Clone, Debug, Serialize)]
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
#[derive(Clone, Debug, Serialize)]
pub struct Trend {
    /// What the paper says.
    pub trend: String,
    /// Whether it holds.
    pub holds: bool,
    /// The figures it is read on.
    pub figures: Vec<Reading>,
}

/// One figure of a trend.
#[derive(Clone, Debug, Serialize)]
pub struct Reading {
    /// The figure (a column of `sweep.csv`).
    pub figure: String,
    /// Whether the figure moves the stated way.
    pub holds: bool,
    /// The figure at every value, by falling P_pl.
    pub points: Vec<Point>,
    /// Last mean minus first (relative to the first, for "hardly changes").
    pub change: f64,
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
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    let paired = |figure: &str, direction: Direction| -> Option<Paired> {
        let k = figure_index(figure)?;
        let (first, last) = (order.first()?.1, order.last()?.1);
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
        Some(Paired {
            packings: ends.len(),
            in_direction,
            mean: mean?,
            std: std?,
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
        let (holds, change) = match direction {
            Direction::Grows => (whole > 0.0 && !against(1.0), whole),
            Direction::Falls => (whole < 0.0 && !against(-1.0), whole),
            Direction::Steady => {
                let change = (last.mean - first.mean) / first.mean;
                (change.abs() < 0.1, change)
            }
        };
        Some(Reading {
            figure: figure.to_string(),
            holds,
            exceeds_spread: first.std.zip(last.std).map(|(a, b)| whole.abs() > a + b),
            paired: paired(figure, direction),
            points,
            change,
        })
    };
    let trend = |trend: &str, figures: Vec<Option<Reading>>| -> Option<Trend> {
        let figures: Vec<Reading> = figures.into_iter().collect::<Option<_>>()?;
        Some(Trend {
            trend: trend.to_string(),
            holds: figures.iter().all(|f| f.holds),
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
            vec![judge("strain_at_peak", Direction::Grows)],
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

/// `trends.md`: one line per trend with its numbers.
pub fn markdown(trends: &[Trend]) -> String {
    let mut text = String::from(
        "# The paper's trends as P_pl falls\n\n| trend | figure | holds | values (mean ± std) | change | exceeds the seed spread | packing by packing |\n|---|---|---|---|---|---|---|\n",
    );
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
                    "{} of {} the stated way, Δ {:.4e} ± {:.1e}",
                    p.in_direction, p.packings, p.mean, p.std
                ),
                None => "one packing".into(),
            };
            text.push_str(&format!(
                "| {} | `{}` | {} | {} | {:.4e} | {} | {} |\n",
                t.trend,
                f.figure,
                if f.holds { "holds" } else { "does not hold" },
                values.join("; "),
                f.change,
                spread,
                paired
            ));
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::sweep::{figures, Measured};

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
        // E_d is read as falling: no packing goes that way.
        let dissipation = &trends[2].figures[1];
        assert_eq!(dissipation.figure, "E_d");
        assert_eq!(dissipation.paired.as_ref().unwrap().in_direction, 0);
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
