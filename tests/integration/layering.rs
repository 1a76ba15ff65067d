//! The crate's layering, checked on the source: every top-level module of `src/` imports only
//! from layers below its own (or, inside a layer, from modules listed before it), so there is
//! no import cycle between top-level modules; and the files inside a folder import each
//! other without cycles. `docs/ARCHITECTURE.md` shows the same table.
//!
//! A reference is any `crate::NAME` in code (comments are ignored, test modules are not).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Layers bottom-up; inside a layer a module may import the ones listed before it.
const LAYERS: [(&str, &[&str]); 6] = [
    ("leaves", &["bundle", "rng", "plant", "traj", "actuator", "telemetry", "config", "input"]),
    ("core", &["ident", "planners", "controllers", "sim", "roa", "rl"]),
    ("I/O", &["hardware", "record"]),
    ("runtime", &["runtime"]),
    ("session", &["session"]),
    ("top", &["script", "analysis", "app", "ui", "cli"]),
];

fn rank(module: &str) -> Option<(usize, usize)> {
    LAYERS.iter().enumerate().find_map(|(l, (_, ms))| ms.iter().position(|m| *m == module).map(|i| (l, i)))
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a line, without its `//` comment (string literals here never contain `//`
/// followed by `crate::`).
fn code(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// Every identifier following `prefix` in the code of `text`.
fn references<'a>(text: &'a str, prefix: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    for line in text.lines().map(code) {
        let mut rest = line;
        while let Some(i) = rest.find(prefix) {
            let after = &rest[i + prefix.len()..];
            let end = after.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(after.len());
            if end > 0 && (i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric()) {
                out.push(&after[..end]);
            }
            rest = &after[end..];
        }
    }
    out
}

/// Strongly connected components with more than one node (Tarjan).
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        e: &'a BTreeMap<String, BTreeSet<String>>,
        idx: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.idx.len();
        t.idx.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        for w in t.e.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !t.idx.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.idx[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.idx[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t =
        T { e: edges, idx: BTreeMap::new(), low: BTreeMap::new(), stack: vec![], on: BTreeSet::new(), out: vec![] };
    for v in edges.keys() {
        if !t.idx.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

struct Graph {
    /// Top-level module → modules it references.
    top: BTreeMap<String, BTreeSet<String>>,
    /// Per folder: file → sibling files it references.
    inner: BTreeMap<String, BTreeMap<String, BTreeSet<String>>>,
}

fn graph() -> Graph {
    let src = crate::repo("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut g = Graph { top: BTreeMap::new(), inner: BTreeMap::new() };
    for f in files {
        let rel = f.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        let parts: Vec<&str> = rel.split('/').collect();
        let top = parts[0].trim_end_matches(".rs").to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let deps = g.top.entry(top.clone()).or_default();
        for r in references(&text, "crate::") {
            if r != top {
                deps.insert(r.to_string());
            }
        }
        if parts.len() == 2 && parts[1] != "mod.rs" {
            let me = parts[1].trim_end_matches(".rs").to_string();
            let folder = g.inner.entry(top.clone()).or_default();
            let sibs = folder.entry(me.clone()).or_default();
            let own = format!("crate::{top}::");
            for r in references(&text, "super::").into_iter().chain(references(&text, &own)) {
                if r != me && crate::repo(&format!("src/{top}/{r}.rs")).is_file() {
                    sibs.insert(r.to_string());
                }
            }
        }
    }
    g
}

#[test]
fn every_top_level_module_has_a_layer() {
    for m in graph().top.keys() {
        assert!(
            rank(m).is_some(),
            "src/{m} is in no layer of tests/integration/layering.rs (and docs/ARCHITECTURE.md)"
        );
    }
}

#[test]
fn no_module_imports_from_above_its_place_in_the_layers() {
    let g = graph();
    let mut wrong = Vec::new();
    for (m, deps) in &g.top {
        let Some(mine) = rank(m) else { continue };
        for d in deps {
            match rank(d) {
                Some(theirs) if theirs < mine => {}
                Some(theirs) => wrong.push(format!(
                    "{m} ({}) imports {d} ({}{})",
                    LAYERS[mine.0].0,
                    LAYERS[theirs.0].0,
                    if theirs.0 == mine.0 { ", listed after it" } else { ", a layer above" }
                )),
                None => wrong.push(format!("{m} imports crate::{d}, which is not a module")),
            }
        }
    }
    assert!(wrong.is_empty(), "layering violations:\n  {}", wrong.join("\n  "));
}

#[test]
fn no_import_cycles_between_modules_or_inside_a_folder() {
    let g = graph();
    let top = cycles(&g.top);
    assert!(top.is_empty(), "import cycles between top-level modules: {top:?}");
    for (folder, edges) in &g.inner {
        let c = cycles(edges);
        assert!(c.is_empty(), "import cycles inside src/{folder}/: {c:?}");
    }
}

#[test]
fn the_checker_sees_a_cycle_and_a_violation() {
    // The check itself can fail: a planted cycle and an upward import are caught.
    let mut e: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    e.entry("a".into()).or_default().insert("b".into());
    e.entry("b".into()).or_default().insert("a".into());
    assert_eq!(cycles(&e), vec![vec!["a".to_string(), "b".to_string()]]);
    assert!(rank("plant") < rank("cli"));
    assert_eq!(references("use crate::x::{y}; // crate::z", "crate::"), vec!["x"]);
}
