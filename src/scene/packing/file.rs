//! `kind = "file"`: centres from a CSV whose header names at least `x` and `y` (metres, in the
//! box frame: walls at x = 0 and x = W, bottom at y = 0, so centres need r ≤ x ≤ W − r and
//! y ≥ r); other columns (`id`, `radius`, …) are ignored. [`write`] writes such a file, every
//! coordinate to the last bit, so that a packing can be kept, reused or handed to another code.

use std::path::Path;

/// Reads the centres; `Err` names the line and what is wrong with it. Only a regular file is
/// read: a device or a pipe (`/dev/zero`) could feed one endless line.
pub fn read(path: &Path) -> Result<Vec<[f64; 2]>, String> {
    let metadata =
        std::fs::metadata(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if !metadata.is_file() {
        return Err(format!(
            "{} is not a regular file (a packing is a CSV file)",
            path.display()
        ));
    }
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let headers = reader
        .headers()
        .map_err(|e| format!("line 1: {e}"))?
        .clone();
    let column = |name: &str| {
        if headers.iter().filter(|h| *h == name).count() > 1 {
            return Err(format!("line 1: the header names `{name}` twice"));
        }
        headers.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "line 1: the header has no `{name}` column (found: {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let (x, y) = (column("x")?, column("y")?);
    let mut centres = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let record = record.map_err(|e| format!("line {line}: {e}"))?;
        let value = |index: usize, name: &str| {
            let text = record.get(index).unwrap_or("");
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {line}: `{name}` = \"{text}\" is not a finite number"))
        };
        centres.push([value(x, "x")?, value(y, "y")?]);
    }
    if centres.is_empty() {
        return Err("the file lists no elements".into());
    }
    Ok(centres)
}

/// Writes the centres as a CSV with the header `x,y`, each number in its shortest form that reads
/// back to the same bits.
pub fn write(path: &Path, centres: &[[f64; 2]]) -> std::io::Result<()> {
    let mut writer = csv::Writer::from_path(path)?;
    writer.write_record(["x", "y"])?;
    for [x, y] in centres {
        writer.write_record([x.to_string(), y.to_string()])?;
    }
    writer.flush()
}
