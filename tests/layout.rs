//! The engine's files form a hierarchy: no file of `src/engine/` reaches, through its imports,
//! a file that reaches it back (docs/design.md §2). A folder (`forces/`) counts as one module.
//! `mod.rs` declares the modules and the [`dem2d::engine::Engine`] trait the two engines
//! implement: they may take that trait and its state types from it, and nothing else.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// What an engine may take from `mod.rs`: the trait it implements and the state it saves.
const FROM_THE_FACADE: [&str; 3] = ["Engine", "EngineState", "OwnState"];

/// The source of a file up to its tests, without its comments.
fn code(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap();
    text.lines()
        .filter(|line| !line.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every name a file's code reaches through `prefix` (`super::`, `crate::engine::`), with a
/// group `prefix{a, b::c}` giving each of its heads.
fn reached(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for (at, _) in code.match_indices(prefix) {
        let rest = &code[at + prefix.len()..];
        if rest.starts_with("super::") {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap()];
            for item in group.split(',') {
                let head = item.trim().split("::").next().unwrap().trim();
                if !head.is_empty() {
                    names.insert(head.to_string());
                }
            }
        } else {
            let head: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            names.insert(head);
        }
    }
    names
}

/// The engine's modules, each with the modules it reaches.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let engine = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/engine");
    let mut files: Vec<(String, std::path::PathBuf, &str)> = Vec::new();
    for entry in fs::read_dir(&engine).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            for inner in fs::read_dir(&path).unwrap() {
                let inner = inner.unwrap().path();
                let depth = if inner.file_stem().unwrap() == "mod" {
                    "super::"
                } else {
                    "super::super::"
                };
                files.push((stem.clone(), inner, depth));
            }
        } else if stem != "mod" {
            files.push((stem, path, "super::"));
        }
    }
    let modules: BTreeSet<String> = files.iter().map(|(m, _, _)| m.clone()).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, path, parent) in &files {
        let code = code(path);
        let names: BTreeSet<String> = reached(&code, parent)
            .into_iter()
            .chain(reached(&code, "crate::engine::"))
            .collect();
        let edges = graph.entry(module.clone()).or_default();
        for name in names {
            if modules.contains(&name) {
                if &name != module {
                    edges.insert(name);
                }
            } else {
                assert!(
                    FROM_THE_FACADE.contains(&name.as_str()),
                    "{} takes `{name}` from src/engine/mod.rs: take it from the module that \
                     defines it",
                    path.display()
                );
            }
        }
    }
    graph
}

/// A cycle through `module`, if there is one: the path that comes back.
fn cycle_from(
    graph: &BTreeMap<String, BTreeSet<String>>,
    module: &str,
    path: &mut Vec<String>,
) -> Option<Vec<String>> {
    if let Some(start) = path.iter().position(|m| m == module) {
        let mut cycle = path[start..].to_vec();
        cycle.push(module.to_string());
        return Some(cycle);
    }
    path.push(module.to_string());
    for next in graph.get(module).into_iter().flatten() {
        if let Some(cycle) = cycle_from(graph, next, path) {
            return Some(cycle);
        }
    }
    path.pop();
    None
}

#[test]
fn no_file_of_the_engine_reaches_itself_through_its_imports() {
    let graph = imports();
    assert!(graph.len() > 10, "{graph:?}");
    assert!(graph["core"].contains("law") && graph["law"].contains("forces"));
    for module in graph.keys() {
        if let Some(cycle) = cycle_from(&graph, module, &mut Vec::new()) {
            panic!("an import cycle: {}", cycle.join(" → "));
        }
    }
}
