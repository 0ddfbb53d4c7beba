//! `--set KEY=VALUE`: a dotted key into the scene's TOML table and a TOML value.
//!
//! The value is read as TOML (`1e9`, `inf`, `true`, `"paper"`); a bare word that is not TOML
//! (`paper`, `auto`) is taken as a string. Whether the key exists and the value has the right
//! type is decided when the scene is deserialized, which names the key.

use super::InputError;
use crate::engine::EngineKind;

/// `--engine NAME` as the setting it stands for, `run.engine="NAME"`: kept among the other
/// settings, so that a sweep's folder records it with them and a resume runs the same engine.
pub fn engine_setting(engine: EngineKind) -> String {
    format!("run.engine=\"{engine}\"")
}

/// The key of a `KEY=VALUE` setting, trimmed (the whole text when it has no `=`).
pub fn setting_key(setting: &str) -> &str {
    setting
        .split_once('=')
        .map_or(setting, |(key, _)| key)
        .trim()
}

/// Applies one `KEY=VALUE` to the table.
pub fn apply_override(table: &mut toml::Table, setting: &str) -> Result<(), InputError> {
    let (key, text) = setting.split_once('=').ok_or_else(|| {
        InputError::new(
            "--set",
            setting,
            "expected KEY=VALUE, e.g. contact.p_pl=1e9",
        )
    })?;
    let key = key.trim();
    let path: Vec<&str> = key.split('.').collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(InputError::new(
            "--set",
            key,
            "expected a dotted key such as material.radius",
        ));
    }
    let value = parse_value(text.trim());
    if value.is_table() {
        return Err(InputError::new(
            "--set",
            key,
            "takes one value, not a table: set each key on its own (--set material.radius=0.02)",
        ));
    }
    let (last, sections) = path.split_last().expect("split yields one part at least");
    let mut here = table;
    for section in sections {
        let entry = here
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(InputError::new(
                    "--set",
                    key,
                    format!("`{section}` is a value, not a section"),
                ))
            }
        };
    }
    here.insert(last.to_string(), value);
    Ok(())
}

fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("value = {text}"))
        .ok()
        .and_then(|mut t| t.remove("value"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_words_and_sections() {
        let mut table = toml::Table::new();
        apply_override(&mut table, "contact.p_pl=1e9").unwrap();
        apply_override(&mut table, "contact.hertz_constant=textbook").unwrap();
        apply_override(&mut table, "run.dt=auto").unwrap();
        assert_eq!(table["contact"]["p_pl"].as_float(), Some(1e9));
        assert_eq!(
            table["contact"]["hertz_constant"].as_str(),
            Some("textbook")
        );
        assert_eq!(table["run"]["dt"].as_str(), Some("auto"));
        assert!(apply_override(&mut table, "nokey").is_err());
        assert!(apply_override(&mut table, "contact..x=1").is_err());
        assert!(apply_override(&mut table, "contact.p_pl.x=1").is_err());
    }
}
