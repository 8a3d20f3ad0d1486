//! The layout's rules (docs/ARCHITECTURE.md) that a reader of the sources can check: no
//! two modules import each other, whether top-level modules (`crate::a` from `b`) or
//! modules of one folder (`super::a` from `b`, both in `dfa/`), directly or around a
//! longer cycle; `explicit` and `numeric` never name the symbolic stack; only `dd` names a
//! decision-diagram crate. Comments do not count, nor do the unit tests at the end of a
//! file (from its `#[cfg(test)]` on), which may reach across modules to compare them.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every source file as (module path, text without comments), `src/dfa/compose.rs` as
/// `["dfa", "compose"]` and `src/dfa/mod.rs` as `["dfa"]`.
fn sources() -> Vec<(Vec<String>, String)> {
    fn walk(dir: &Path, base: &Path, out: &mut Vec<(Vec<String>, String)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, base, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(base).unwrap().with_extension("");
                let mut path: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().to_string())
                    .collect();
                if path
                    .last()
                    .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
                {
                    path.pop();
                }
                let whole = std::fs::read_to_string(&p).unwrap();
                let code = whole.split("#[cfg(test)]").next().unwrap_or("");
                let text: String = code
                    .lines()
                    .map(|l| match l.find("//") {
                        Some(i) => &l[..i],
                        None => l,
                    })
                    .collect::<Vec<_>>()
                    .join("\n");
                out.push((path, text));
            }
        }
    }
    let src = common::root().join("src");
    let mut out = Vec::new();
    walk(&src, &src, &mut out);
    out
}

/// The identifiers that follow `prefix` in `text` (`crate::dfa::Dfa` gives `dfa`).
fn after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.insert(name);
        }
        // `super::{a, b}`: the names in the braces.
        if let Some(braced) = rest.strip_prefix('{') {
            let inner: String = braced.chars().take_while(|&c| c != '}').collect();
            for n in inner.split(',') {
                let n: String = n
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !n.is_empty() {
                    out.insert(n);
                }
            }
        }
    }
    out
}

/// A cycle in `graph`, if there is one.
fn cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        n: &str,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == m).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(g, m, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(graph, n, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_two_modules_import_each_other() {
    let files = sources();
    let top: BTreeSet<String> = files
        .iter()
        .filter_map(|(p, _)| p.first().cloned())
        .collect();
    // Top-level modules: `crate::x` from a file under another top-level module.
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (path, text) in &files {
        let Some(me) = path.first() else { continue };
        for m in after(text, "crate::") {
            if top.contains(&m) && &m != me && me != "cli" && me != "main" {
                graph.entry(me.clone()).or_default().insert(m);
            }
        }
    }
    assert_eq!(cycle(&graph), None, "top-level modules import each other");
    // Modules of one folder: `super::x` from a sibling file.
    let mut folders: BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (path, text) in &files {
        if path.len() < 2 {
            continue;
        }
        let (parent, me) = (
            path[..path.len() - 1].to_vec(),
            path[path.len() - 1].clone(),
        );
        let siblings: BTreeSet<String> = files
            .iter()
            .filter(|(p, _)| p.len() == path.len() && p[..p.len() - 1] == parent[..])
            .map(|(p, _)| p[p.len() - 1].clone())
            .collect();
        let mut named = after(text, "super::");
        let full = format!("crate::{}::", parent.join("::"));
        named.extend(after(text, &full));
        for m in named {
            if siblings.contains(&m) && m != me {
                folders
                    .entry(parent.clone())
                    .or_default()
                    .entry(me.clone())
                    .or_default()
                    .insert(m);
            }
        }
    }
    for (folder, g) in &folders {
        assert_eq!(
            cycle(g),
            None,
            "modules of {} import each other",
            folder.join("::")
        );
    }
}

#[test]
fn the_engines_and_the_dd_crates_stay_in_their_places() {
    for (path, text) in sources() {
        let me = path.join("::");
        let first = path.first().map(String::as_str).unwrap_or("");
        if matches!(first, "explicit" | "numeric") {
            assert!(
                !text.contains("crate::symbolic") && !text.contains("crate::dd::"),
                "{me} names the symbolic stack"
            );
        }
        if first != "dd" {
            for krate in ["oxidd", "biodivine_lib_bdd"] {
                assert!(
                    !text.contains(&format!("{krate}::"))
                        && !text.contains(&format!("use {krate}")),
                    "{me} names {krate}; only `dd` may"
                );
            }
        }
    }
}

/// `config` only gathers the settings types (every line of its code a `pub use` of a type
/// from the module that owns it), and no stage of the pipeline reaches them through it:
/// only `cli` (and the Python package and the tests, outside `src/`) may.
#[test]
fn config_only_gathers_the_settings_their_modules_own() {
    for (path, text) in sources() {
        let me = path.join("::");
        let first = path.first().map(String::as_str).unwrap_or("");
        if first == "config" {
            for item in text.split(';').map(str::trim).filter(|l| !l.is_empty()) {
                assert!(
                    item.starts_with("pub use crate::"),
                    "config holds more than re-exports: {item}"
                );
            }
        } else if first != "cli" {
            assert!(
                !text.contains("crate::config"),
                "{me} imports crate::config; import the settings from the module that owns them"
            );
        }
    }
}
