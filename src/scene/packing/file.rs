//! `kind = "file"`: centres from a CSV whose header names at least `x` and `y` (metres, in the
//! box frame: walls at x = 0 and x = W, bottom at y = 0, so centres need r ≤ x ≤ W − r and
//! y ≥ r), and the initial motion when it names `vx`, `vy` (m/s) or `omega` (rad/s; each
//! missing one is 0). `id` is allowed and not read, `radius` allowed when every element has the
//! scene's `material.radius` (a dump of a run reads back: its other columns are refused, as is
//! any column not listed here, rather than ignored). [`write`] writes such a file, every
//! coordinate to the last bit, so that a packing can be kept, reused or handed to another code.

use std::path::Path;

use super::Motion;

/// The columns a packing file may have.
pub const COLUMNS: [&str; 7] = ["x", "y", "vx", "vy", "omega", "id", "radius"];

/// What a packing file lists: the centres, the motion when it gives one, the radii when it
/// names them.
pub struct Listing {
    /// The centres (m).
    pub centres: Vec<[f64; 2]>,
    /// Each element's velocity and spin, when the file names `vx`, `vy` or `omega`.
    pub motion: Option<Vec<Motion>>,
    /// Each element's radius, when the file names `radius`.
    pub radii: Option<Vec<f64>>,
}

/// Reads the listing; `Err` names the line and what is wrong with it. Only a regular file is
/// read: a device or a pipe (`/dev/zero`) could feed one endless line.
pub fn read(path: &Path) -> Result<Listing, String> {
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
    if let Some(unknown) = headers.iter().find(|h| !COLUMNS.contains(h)) {
        return Err(format!(
            "line 1: the header names `{unknown}`, which a packing file does not have (its \
             columns: {}; x and y are required)",
            COLUMNS.join(", ")
        ));
    }
    let optional = |name: &str| {
        if headers.iter().filter(|h| *h == name).count() > 1 {
            return Err(format!("line 1: the header names `{name}` twice"));
        }
        Ok(headers.iter().position(|h| h == name))
    };
    let column = |name: &str| {
        optional(name)?.ok_or_else(|| {
            format!(
                "line 1: the header has no `{name}` column (found: {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let (x, y) = (column("x")?, column("y")?);
    let (vx, vy, omega) = (optional("vx")?, optional("vy")?, optional("omega")?);
    let moving = vx.is_some() || vy.is_some() || omega.is_some();
    let radius = optional("radius")?;
    optional("id")?;
    let (mut centres, mut motion, mut radii) = (Vec::new(), Vec::new(), Vec::new());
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
        let or_zero = |index: Option<usize>, name: &str| index.map_or(Ok(0.0), |k| value(k, name));
        centres.push([value(x, "x")?, value(y, "y")?]);
        if moving {
            motion.push(Motion {
                velocity: [or_zero(vx, "vx")?, or_zero(vy, "vy")?],
                spin: or_zero(omega, "omega")?,
            });
        }
        if let Some(k) = radius {
            radii.push(value(k, "radius")?);
        }
    }
    if centres.is_empty() {
        return Err("the file lists no elements".into());
    }
    Ok(Listing {
        centres,
        motion: moving.then_some(motion),
        radii: radius.map(|_| radii),
    })
}

/// Writes the centres as a CSV with the header `x,y`, each number in its shortest form that reads
/// back to the same bits.
pub fn write(path: &Path, centres: &[[f64; 2]], radii: &[f64]) -> std::io::Result<()> {
    let mut writer = csv::Writer::from_path(path)?;
    if radii.is_empty() {
        writer.write_record(["x", "y"])?;
        for [x, y] in centres {
            writer.write_record([x.to_string(), y.to_string()])?;
        }
    } else {
        writer.write_record(["x", "y", "radius"])?;
        for ([x, y], r) in centres.iter().zip(radii) {
            writer.write_record([x.to_string(), y.to_string(), r.to_string()])?;
        }
    }
    writer.flush()
}
