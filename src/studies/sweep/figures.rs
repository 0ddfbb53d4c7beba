//! The sweep's figures: the P(ε) of every value overlaid, and its energies, panel by panel.

use std::path::Path;

use super::{Definition, Row};
use crate::engine::ledger::columns;
use crate::output::observers::energy_lines;
use crate::output::record::read_columns_where_present;
use crate::report::plots::{grid, line_chart, Panel, PlotError, Series, PALETTE};
use crate::run::OutputError;

/// `fig1-deformation.svg`: the averaged P(ε) of every value overlaid, with the applied
/// pressure; `fig2-energies.svg`: one panel per value, on the same axes, with every ledger
/// column. Each value is drawn from its first packing that ran.
pub(super) fn draw_figures(
    definition: &Definition,
    rows: &[Row],
    out: &Path,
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
    names.extend(columns(true).iter().map(|c| c.name));
    for (k, value) in definition.values.iter().enumerate() {
        let readable = rows.iter().filter(|r| &r.value == value).find_map(|r| {
            // A member under a law without a dashpot has no E_visc: an empty column.
            let path = out.join(r.folder()).join("timeseries.csv");
            read_columns_where_present(&path, &names).ok()
        });
        let Some(columns) = readable else {
            continue;
        };
        let pairs = |x: usize, y: usize, scale: f64| -> Vec<(f64, f64)> {
            columns[x]
                .iter()
                .zip(&columns[y])
                .map(|(&a, &b)| (a * scale, b * 1e-6))
                .collect()
        };
        let label = format!("{} = {value}", definition.key);
        deformation.push(Series {
            label: label.clone(),
            colour: PALETTE[k % PALETTE.len()],
            width: 2,
            points: pairs(2, 3, 1.0),
        });
        applied.get_or_insert_with(|| Series {
            label: "applied f(t)/(W·2r)".into(),
            colour: [120, 120, 120],
            width: 1,
            points: pairs(1, 4, 1.0),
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
        energies.push(Panel {
            caption: label,
            x_label: "time (ms)".into(),
            y_label: "energy (J)".into(),
            lines,
        });
    }
    deformation.extend(applied);
    let name = definition
        .scene
        .file_stem()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let interrupted = rows.iter().filter(|r| r.interrupted()).count();
    let title = match interrupted {
        0 => format!("{name}: sweep of {}", definition.key),
        n => format!(
            "{name}: sweep of {} (interrupted: {n} of {} runs unfinished)",
            definition.key,
            rows.len()
        ),
    };
    let path = out.join("fig1-deformation.svg");
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: PlotError| OutputError::new(&path, std::io::Error::other(e.message))
    };
    line_chart(
        &path,
        &format!("{title}, P(ε) averaged over run.pressure_window"),
        "strain ε (averaged)",
        "pressure (MPa)",
        &deformation,
    )
    .map_err(fail(&path))?;
    let path = out.join("fig2-energies.svg");
    grid(&path, &title, &energies, true).map_err(fail(&path))
}
