//! The layout docs/architecture.md promises: within each crate, no module imports a
//! module that (directly or through others) imports it. Checked on the `use` and path
//! references (`crate::a::b`, `super::c`) of every file under `crates/*/src`, test
//! modules and comments left out, a directory module's re-exports of its own children
//! not counted as imports.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The module path of `file` under `src` (`eval/judge.rs` → `eval::judge`, `eval/mod.rs`
/// → `eval`, `lib.rs` → ``).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .filter(|p| p != "mod" && p != "lib" && p != "main")
        .collect();
    parts.join("::")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without its `#[cfg(test)]` tail and its comments.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules a file's code refers to: the longest prefix of each `crate::…` path
/// that names a module, and `super::x` resolved against the file's own module.
fn references(module: &str, text: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let ident = |c: char| c.is_alphanumeric() || c == '_' || c == ':';
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        let tail = &rest[i + 7..];
        let path: String = tail.chars().take_while(|&c| ident(c)).collect();
        let parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
        if let Some(m) = (1..=parts.len())
            .rev()
            .map(|k| parts[..k].join("::"))
            .find(|m| modules.contains(m))
        {
            out.insert(m);
        }
        rest = tail;
    }
    let parent = module.rsplit_once("::").map_or("", |(p, _)| p);
    let mut rest = text;
    while let Some(i) = rest.find("super::") {
        let tail = &rest[i + 7..];
        let name: String = tail
            .chars()
            .take_while(|&c| c.is_alphanumeric() || c == '_')
            .collect();
        let m = if parent.is_empty() {
            name
        } else {
            format!("{parent}::{name}")
        };
        if modules.contains(&m) {
            out.insert(m);
        }
        rest = tail;
    }
    out.remove(module);
    out
}

/// A circle of modules reached from `start`, if any.
fn circle(
    graph: &BTreeMap<String, BTreeSet<String>>,
    node: &str,
    path: &mut Vec<String>,
    done: &mut BTreeSet<String>,
) -> Option<Vec<String>> {
    if let Some(i) = path.iter().position(|p| p == node) {
        let mut c = path[i..].to_vec();
        c.push(node.to_string());
        return Some(c);
    }
    if done.contains(node) {
        return None;
    }
    path.push(node.to_string());
    for next in graph.get(node).into_iter().flatten() {
        if let Some(c) = circle(graph, next, path, done) {
            return Some(c);
        }
    }
    path.pop();
    done.insert(node.to_string());
    None
}

#[test]
fn no_module_imports_one_that_imports_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    let mut checked = 0;
    for krate in std::fs::read_dir(&root).unwrap() {
        let src = krate.unwrap().path().join("src");
        if !src.is_dir() {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let modules: BTreeSet<String> = files.iter().map(|f| module_of(&src, f)).collect();
        let graph: BTreeMap<String, BTreeSet<String>> = files
            .iter()
            .map(|f| {
                let m = module_of(&src, f);
                let text = code(&std::fs::read_to_string(f).unwrap());
                let refs = references(&m, &text, &modules);
                (m, refs)
            })
            .collect();
        let mut done = BTreeSet::new();
        for m in graph.keys() {
            if let Some(c) = circle(&graph, m, &mut Vec::new(), &mut done) {
                panic!(
                    "{}: modules import each other: {}",
                    src.display(),
                    c.join(" → ")
                );
            }
        }
        checked += graph.len();
    }
    assert!(
        checked > 50,
        "only {checked} modules found under crates/*/src"
    );
}
