//! `sweep.csv`, `sweep-mean.csv` and, for a sweep of `contact.p_pl`, the paper's trends.

use std::path::Path;

use super::{figures, header, Definition, Row};
use crate::run::OutputError;
use crate::studies::statistics::mean_and_std;
use crate::studies::trends::{markdown, trends};

pub(super) fn csv_error(path: &Path) -> impl Fn(csv::Error) -> OutputError + '_ {
    move |e| OutputError::new(path, std::io::Error::other(e))
}

/// Writes `sweep.csv` and `sweep-mean.csv`, and for a sweep of `contact.p_pl` the paper's
/// trends (`trends.json`, `trends.md`, see [`super::trends`]).
pub(super) fn write_tables(
    definition: &Definition,
    rows: &[Row],
    out: &Path,
) -> Result<(), OutputError> {
    write_rows(definition, rows, out)?;

    let path = out.join("sweep-mean.csv");
    let mut writer = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    let mut header = vec![definition.key.clone(), "runs".into(), "completed".into()];
    for figure in figures() {
        header.push(format!("{}_mean", figure.name));
        header.push(format!("{}_std", figure.name));
    }
    writer.write_record(&header).map_err(csv_error(&path))?;
    for value in &definition.values {
        let of_value: Vec<&Row> = rows.iter().filter(|r| &r.value == value).collect();
        if of_value.is_empty() {
            continue;
        }
        let completed: Vec<&Row> = of_value.iter().copied().filter(|r| r.completed()).collect();
        let mut record = vec![
            value.clone(),
            of_value.len().to_string(),
            completed.len().to_string(),
        ];
        for k in 0..figures().len() {
            let samples: Vec<f64> = completed.iter().filter_map(|r| r.figure(k)).collect();
            let (mean, std) = mean_and_std(&samples);
            record.push(mean.map_or(String::new(), |m| m.to_string()));
            record.push(std.map_or(String::new(), |s| s.to_string()));
        }
        writer.write_record(&record).map_err(csv_error(&path))?;
    }
    writer.flush().map_err(|e| OutputError::new(&path, e))?;
    let interrupted = rows.iter().filter(|r| r.interrupted()).count();
    if definition.key == "contact.p_pl" && interrupted > 0 {
        let path = out.join("trends.json");
        if path.is_file() {
            std::fs::remove_file(&path).map_err(|e| OutputError::new(&path, e))?;
        }
        let path = out.join("trends.md");
        let text = format!(
            "# The paper's trends as P_pl falls\n\nNot read: the sweep was interrupted, {interrupted} \
             of its {} runs did not finish. `dem2d sweep --resume DIR` completes it and reads \
             them.\n",
            rows.len()
        );
        std::fs::write(&path, text).map_err(|e| OutputError::new(&path, e))?;
    } else if definition.key == "contact.p_pl" {
        if let Some(trends) = trends(&definition.values, rows) {
            let path = out.join("trends.json");
            let text = serde_json::to_string_pretty(&trends).expect("trends serialize");
            std::fs::write(&path, text + "\n").map_err(|e| OutputError::new(&path, e))?;
            let path = out.join("trends.md");
            std::fs::write(&path, markdown(&trends)).map_err(|e| OutputError::new(&path, e))?;
        }
    }
    Ok(())
}

/// Writes `sweep.csv` with `rows`, whole or not at all.
pub(super) fn write_rows(
    definition: &Definition,
    rows: &[Row],
    out: &Path,
) -> Result<(), OutputError> {
    let path = out.join("sweep.csv");
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer
        .write_record(header(&definition.key))
        .map_err(csv_error(&path))?;
    for row in rows {
        writer
            .write_record(row.fields())
            .map_err(csv_error(&path))?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| OutputError::new(&path, std::io::Error::other(e.to_string())))?;
    crate::output::folder::write_atomically(&path, bytes)
}
