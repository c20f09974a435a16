//! The code map of `docs/design.md` against the code: every crate of every cargo
//! workspace in the repository has a row with its path and package, and the row's
//! "may import" column names exactly its project dependencies as `cargo metadata`
//! reports them.
//!
//! The column's backticked names are project crates by short name (the package name
//! without `ndo-smc-`; `core` for `ndo-smc`); anything else there (external crates,
//! text in parentheses) is prose. Before `tests:` stand the normal and build
//! dependencies, after it the dev-dependencies that are not also normal ones.

use crate::layer_table::uncommented;
use cargo_metadata::{DependencyKind, MetadataCommand};
use std::collections::BTreeSet;
use std::path::Path;

/// The line that precedes the code map table.
const MARKER: &str = "<!-- code map -->";

/// One row of the code map.
#[derive(Debug, Default, PartialEq)]
pub struct Row {
    /// Folder, from the repository root.
    pub path: String,
    /// The package built there, if it is a crate.
    pub package: Option<String>,
    /// Project crates it may import (short names).
    pub imports: BTreeSet<String>,
    /// Project crates only its tests may import.
    pub test_imports: BTreeSet<String>,
}

/// One crate, as cargo sees it.
#[derive(Debug, Default)]
pub struct Crate {
    /// Folder, from the repository root.
    pub path: String,
    /// Package name.
    pub package: String,
    /// Project crates among its normal and build dependencies (short names).
    pub imports: BTreeSet<String>,
    /// Project crates among its dev-dependencies only.
    pub test_imports: BTreeSet<String>,
}

/// The rows of the table after [`MARKER`] (an empty list without one).
pub fn rows(doc: &str) -> Vec<Row> {
    doc.lines()
        .skip_while(|l| l.trim() != MARKER)
        .skip(1)
        .skip_while(|l| l.trim().is_empty())
        .take_while(|l| l.trim_start().starts_with('|'))
        .skip(2)
        .map(|line| {
            let cells: Vec<&str> = line.trim().trim_matches('|').split('|').collect();
            let first = backticked(cells.first().copied().unwrap_or(""));
            let imports = uncommented(cells.get(2).copied().unwrap_or(""));
            let (normal, tests) = imports.split_once("tests:").unwrap_or((&imports, ""));
            Row {
                path: first.first().cloned().unwrap_or_default(),
                package: first.get(1).cloned(),
                imports: backticked(normal).into_iter().collect(),
                test_imports: backticked(tests).into_iter().collect(),
            }
        })
        .collect()
}

/// The backticked words of `text`, in order.
fn backticked(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(|s| s.trim().trim_end_matches('/').to_owned())
        .collect()
}

/// A project crate's name in the code map.
fn short(package: &str) -> String {
    match package.strip_prefix("ndo-smc-") {
        Some(rest) => rest.to_owned(),
        None if package == "ndo-smc" => "core".to_owned(),
        None => package.to_owned(),
    }
}

/// Every crate of every workspace under `root` (a workspace is a `Cargo.toml` with a
/// `[workspace]` table), read with `cargo metadata --no-deps`; also every `Cargo.toml`
/// package that no workspace holds, as an error.
pub fn crates(root: &Path) -> Result<Vec<Crate>, String> {
    let manifests = manifests(root);
    let mut found: Vec<Crate> = Vec::new();
    for manifest in &manifests {
        let text = std::fs::read_to_string(manifest).map_err(|e| e.to_string())?;
        if !text.lines().any(|l| l.trim() == "[workspace]") {
            continue;
        }
        let metadata = MetadataCommand::new()
            .manifest_path(manifest)
            .no_deps()
            .exec()
            .map_err(|e| format!("{}: {e}", manifest.display()))?;
        for package in metadata.packages {
            let dir = package.manifest_path.parent().map(|p| p.as_std_path());
            let path = relative(root, dir.unwrap_or(root));
            if found.iter().any(|c| c.path == path) {
                continue;
            }
            let project = |kinds: &[DependencyKind]| -> BTreeSet<String> {
                package
                    .dependencies
                    .iter()
                    .filter(|d| d.path.is_some() && kinds.contains(&d.kind))
                    .map(|d| short(&d.name))
                    .collect()
            };
            let imports = project(&[DependencyKind::Normal, DependencyKind::Build]);
            let test_imports = project(&[DependencyKind::Development])
                .difference(&imports)
                .cloned()
                .collect();
            found.push(Crate {
                path,
                package: package.name.to_string(),
                imports,
                test_imports,
            });
        }
    }
    for manifest in &manifests {
        let text = std::fs::read_to_string(manifest).map_err(|e| e.to_string())?;
        let path = relative(root, manifest.parent().unwrap_or(root));
        if text.lines().any(|l| l.trim() == "[package]") && !found.iter().any(|c| c.path == path) {
            return Err(format!("{path}/Cargo.toml is in no cargo workspace"));
        }
    }
    Ok(found)
}

/// Every `Cargo.toml` under `root`, outside hidden and `target` folders.
fn manifests(root: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if path.is_dir() && !name.starts_with('.') && name != "target" {
                dirs.push(path);
            } else if name == "Cargo.toml" {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

fn relative(root: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(root).unwrap_or(path);
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.is_empty() {
        ".".to_owned()
    } else {
        parts.join("/")
    }
}

/// Where the code map and the crates disagree; `exists` says whether a row's folder is
/// there. Empty when the map is true.
pub fn differences(rows: &[Row], crates: &[Crate], exists: impl Fn(&str) -> bool) -> Vec<String> {
    let mut out = Vec::new();
    for c in crates {
        let Some(row) = rows.iter().find(|r| r.path == c.path) else {
            out.push(format!(
                "crate `{}` (`{}`) has no row in the code map",
                c.path, c.package
            ));
            continue;
        };
        if row.package.as_deref() != Some(c.package.as_str()) {
            out.push(format!(
                "`{}`: the code map names package {:?}, Cargo.toml `{}`",
                c.path, row.package, c.package
            ));
        }
        if row.imports != c.imports {
            out.push(format!(
                "`{}`: may import {:?}, its dependencies are {:?}",
                c.path, row.imports, c.imports
            ));
        }
        if row.test_imports != c.test_imports {
            out.push(format!(
                "`{}`: its tests may import {:?}, its dev-dependencies are {:?}",
                c.path, row.test_imports, c.test_imports
            ));
        }
    }
    for row in rows {
        let is_crate = crates.iter().any(|c| c.path == row.path);
        if !exists(&row.path) {
            out.push(format!("code map row `{}`: no such folder", row.path));
        } else if row.package.is_some() && !is_crate {
            out.push(format!(
                "code map row `{}` names a package, but no crate is there",
                row.path
            ));
        }
    }
    out
}

/// Folder of the emulation harness, which nothing outside it may import.
const HARNESS: &str = "crates/firmware/emulation/";

/// Every crate outside [`HARNESS`] that depends (normally or in its tests) on one inside.
pub fn harness_users(crates: &[Crate]) -> Vec<String> {
    let harness: BTreeSet<String> = crates
        .iter()
        .filter(|c| c.path.starts_with(HARNESS))
        .map(|c| short(&c.package))
        .collect();
    crates
        .iter()
        .filter(|c| !c.path.starts_with(HARNESS))
        .flat_map(|c| {
            c.imports
                .iter()
                .chain(&c.test_imports)
                .filter(|d| harness.contains(*d))
                .map(move |d| format!("`{}` imports `{d}` of the emulation harness", c.path))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::repo_root;

    #[test]
    fn the_code_map_names_every_crate_with_its_project_dependencies() {
        let root = repo_root();
        let doc = std::fs::read_to_string(root.join("docs/design.md")).unwrap();
        let rows = rows(&doc);
        assert!(rows.len() > 10, "no code map after {MARKER:?}: {rows:?}");
        let crates = crates(&root).unwrap();
        assert!(crates.iter().any(|c| c.package == "ndo-smc-pil-host"));
        assert_eq!(
            differences(&rows, &crates, |p| root.join(p).is_dir()),
            Vec::<String>::new()
        );
        assert_eq!(harness_users(&crates), Vec::<String>::new());
    }

    #[test]
    fn the_product_importing_the_harness_is_found() {
        let mut crates = fixture();
        crates.push(Crate {
            path: "crates/firmware/emulation/pil-kernel".into(),
            package: "ndo-smc-pil-kernel".into(),
            imports: ["core".to_owned()].into(),
            ..Crate::default()
        });
        assert_eq!(harness_users(&crates), Vec::<String>::new());
        crates[1].test_imports.insert("pil-kernel".into());
        assert_eq!(
            harness_users(&crates),
            ["`crates/b` imports `pil-kernel` of the emulation harness"]
        );
    }

    const DOC: &str = "\
<!-- code map -->
| path | what it is | may import |
|---|---|---|
| `crates/a` (`ndo-smc-a`) | a | `core` (and libm; not `b`) |
| `crates/b` (`ndo-smc-b`) | b | `a`; tests: `core` |
| `tools/c/` | c | standard library |
";

    fn fixture() -> Vec<Crate> {
        let set = |names: &[&str]| names.iter().map(|n| (*n).to_owned()).collect();
        vec![
            Crate {
                path: "crates/a".into(),
                package: "ndo-smc-a".into(),
                imports: set(&["core"]),
                test_imports: set(&[]),
            },
            Crate {
                path: "crates/b".into(),
                package: "ndo-smc-b".into(),
                imports: set(&["a"]),
                test_imports: set(&["core"]),
            },
        ]
    }

    #[test]
    fn a_true_map_has_no_differences() {
        let rows = rows(DOC);
        assert_eq!(rows[2].path, "tools/c");
        assert_eq!(rows[2].package, None);
        assert_eq!(
            differences(&rows, &fixture(), |_| true),
            Vec::<String>::new()
        );
    }

    #[test]
    fn an_added_moved_or_newly_dependent_crate_is_a_difference() {
        let rows = rows(DOC);
        let mut crates = fixture();
        crates[0].imports.insert("plant".into());
        crates[1].path = "crates/emulation/b".into();
        crates.push(Crate {
            path: "crates/d".into(),
            package: "ndo-smc-d".into(),
            ..Crate::default()
        });
        let found = differences(&rows, &crates, |p| p != "crates/b");
        assert_eq!(
            found,
            [
                "`crates/a`: may import {\"core\"}, its dependencies are {\"core\", \"plant\"}",
                "crate `crates/emulation/b` (`ndo-smc-b`) has no row in the code map",
                "crate `crates/d` (`ndo-smc-d`) has no row in the code map",
                "code map row `crates/b`: no such folder",
            ]
        );
    }

    #[test]
    fn short_names_drop_the_project_prefix() {
        assert_eq!(short("ndo-smc"), "core");
        assert_eq!(short("ndo-smc-pil-kernel"), "pil-kernel");
        assert_eq!(short("xtask"), "xtask");
    }
}
