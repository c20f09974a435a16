//! The harness's reading order, enforced: a module imports only from the layers below it
//! (`src/lib.rs`), and within `sim`, `verdict` and `report` only from the modules before
//! it in its parent's documented order. Test code is exempt (it may use any layer).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Top-level modules by layer (lib.rs).
const LAYERS: [(&str, usize); 11] = [
    ("controller", 0),
    ("format", 0),
    ("output", 0),
    ("progress", 0),
    ("scenario", 1),
    ("sim", 2),
    ("plan", 3),
    ("verdict", 4),
    ("report", 5),
    ("cli", 6),
    ("run", 7),
];

/// Children in reading order, where a parent documents one.
const ORDERS: [(&str, &[&str]); 3] = [
    ("sim", &["trace", "law", "closed_loop", "inject"]),
    (
        "verdict",
        &[
            "finding",
            "metrics",
            "error",
            "score",
            "claims",
            "golden",
            "agreement",
            "faults",
            "soak",
            "studies",
            "budget",
            "firmware",
            "known",
        ],
    ),
    (
        "report",
        &[
            "markdown",
            "agreement",
            "faults",
            "firmware",
            "soak",
            "studies",
            "budget",
            "plots",
            "replay",
            "write",
        ],
    ),
];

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

/// `src/verdict/claims.rs` → ["verdict", "claims"]; `tests.rs` files and `test_util` → None.
fn module_of(src: &Path, file: &Path) -> Option<Vec<String>> {
    let rel = file.strip_prefix(src).ok()?.with_extension("");
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.last()?;
    if last == "tests" || last == "test_util" || last == "lib" || last == "main" {
        return None;
    }
    Some(parts)
}

/// The module paths a file's non-test code names with `crate::…` or `super::…`.
fn imports(module: &[String], text: &str) -> Vec<Vec<String>> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = Vec::new();
    for (prefix, base) in [
        ("crate::", Vec::new()),
        ("super::", module[..module.len() - 1].to_vec()),
    ] {
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let path: Vec<String> = rest
                .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .next()
                .unwrap_or("")
                .split("::")
                .take_while(|s| s.chars().next().is_some_and(|c| c.is_lowercase()))
                .map(str::to_string)
                .collect();
            let mut full = base.clone();
            full.extend(path);
            if !full.is_empty() {
                out.push(full);
            }
        }
    }
    out
}

fn rank_of(top: &str) -> usize {
    LAYERS
        .iter()
        .find(|(m, _)| *m == top)
        .unwrap_or_else(|| panic!("module `{top}` is in no layer: add it to LAYERS and lib.rs"))
        .1
}

/// Why `from` may not import `to`, if it may not.
fn violation(from: &[String], to: &[String]) -> Option<String> {
    let (a, b) = (rank_of(&from[0]), rank_of(&to[0]));
    if from[0] != to[0] {
        // Modules of one layer are independent of each other.
        return (b >= a).then(|| format!("layer {a} imports layer {b}"));
    }
    let order = ORDERS.iter().find(|(p, _)| *p == from[0])?.1;
    let (Some(x), Some(y)) = (from.get(1), to.get(1)) else {
        return None;
    };
    if x == y {
        return None;
    }
    let pos = |m: &String| {
        order
            .iter()
            .position(|o| o == m)
            .unwrap_or_else(|| panic!("`{}::{m}` is not in its parent's reading order", from[0]))
    };
    (pos(y) > pos(x)).then(|| format!("`{x}` comes before `{y}` in `{}`'s order", from[0]))
}

fn violations(src: &Path) -> BTreeMap<String, Vec<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut out = BTreeMap::new();
    for f in files {
        let Some(module) = module_of(src, &f) else {
            continue;
        };
        let text = std::fs::read_to_string(&f).unwrap();
        for to in imports(&module, &text) {
            if let Some(why) = violation(&module, &to) {
                out.entry(module.join("::"))
                    .or_insert_with(Vec::new)
                    .push(format!("{}: {why}", to.join("::")));
            }
        }
    }
    out
}

#[test]
fn every_module_imports_only_from_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let v = violations(&src);
    assert!(
        v.is_empty(),
        "imports against the layers of src/lib.rs: {v:#?}"
    );
}

#[test]
fn the_check_finds_an_upward_import() {
    let m = |s: &str| s.split("::").map(str::to_string).collect::<Vec<_>>();
    assert!(violation(&m("scenario::validate"), &m("verdict::claims")).is_some());
    assert!(violation(&m("verdict::claims"), &m("verdict::soak")).is_some());
    assert!(violation(&m("verdict::soak"), &m("verdict::claims")).is_none());
    assert!(violation(&m("report::write"), &m("plan")).is_none());
    assert!(violation(&m("controller"), &m("format")).is_some());
    let text = "use crate::report::Report;\nuse super::finding::Finding;\n#[cfg(test)]\nuse crate::run::x;";
    assert_eq!(
        imports(&m("verdict::claims"), text),
        vec![m("report::Report"), m("verdict::finding::Finding")]
            .into_iter()
            .map(|mut v| {
                v.retain(|s| s.chars().next().is_some_and(|c| c.is_lowercase()));
                v
            })
            .collect::<Vec<_>>()
    );
}
