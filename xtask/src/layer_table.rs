//! Reads a crate's layer table from `docs/design.md`, the one place each checked crate's
//! layer order is written; the layer check ([`crate::layers`]) takes what this returns.
//!
//! A table follows its marker, `<!-- layers: crates/sil/src -->` (the source folder,
//! from the repository root), and has the columns `| layer | modules | what |`. In the
//! modules cell, `` `a`, `b` `` share a step and `` `a` → `b` `` puts `b` one step above
//! `a`; `` `sim`: `trace` → `law` `` names `sim::trace` and `sim::law`, with `sim` itself
//! one step above the last; `;` separates such groups; text in parentheses is a comment;
//! `` `crate` `` is the crate root (`lib.rs`, `main.rs`). A module ranks by (layer,
//! step): it may use only modules of a lower rank. A row names module prefixes, so a new
//! submodule of a listed module needs no row of its own.

use std::fmt;

/// What makes a layer table unreadable, with the line (1-based, in the document) and the
/// cell it is in.
#[derive(Debug, PartialEq)]
pub enum TableError {
    /// No `<!-- layers: SRC -->` marker for this source folder.
    NoMarker { src: String },
    /// The marker is not followed by a table with a header and at least one row.
    NoRows { src: String },
    /// The `layer` cell is not a whole number.
    Layer { line: usize, cell: String },
    /// An item of the `modules` cell names no module in backticks.
    Module { line: usize, item: String },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoMarker { src } => write!(f, "no `<!-- layers: {src} -->` marker"),
            Self::NoRows { src } => write!(f, "the layer table of {src} has no rows"),
            Self::Layer { line, cell } => {
                write!(f, "line {line}: `layer` is not a whole number: {cell:?}")
            }
            Self::Module { line, item } => {
                write!(f, "line {line}: `modules` item names no `module`: {item:?}")
            }
        }
    }
}

/// Steps a layer holds: ranks are `layer * STEPS + step`.
const STEPS: usize = 1000;

/// The layer table of the crate whose sources are in `src` (as the marker names it), as
/// (module path prefix, rank) entries for [`crate::layers::layer_violations`].
pub fn read(doc: &str, src: &str) -> Result<Vec<(String, usize)>, TableError> {
    let marker = format!("<!-- layers: {src} -->");
    let start = doc
        .lines()
        .position(|l| l.trim() == marker)
        .ok_or_else(|| TableError::NoMarker { src: src.into() })?;
    let rows = doc
        .lines()
        .enumerate()
        .skip(start + 1)
        .skip_while(|(_, l)| l.trim().is_empty())
        .take_while(|(_, l)| l.trim_start().starts_with('|'))
        // The header and the separator.
        .skip(2);
    let mut entries = Vec::new();
    for (index, row) in rows {
        let line = index + 1;
        let cells: Vec<&str> = row.trim().trim_matches('|').split('|').collect();
        let layer_cell = cells.first().copied().unwrap_or("").trim();
        let layer: usize = layer_cell.parse().map_err(|_| TableError::Layer {
            line,
            cell: layer_cell.into(),
        })?;
        let modules = uncommented(cells.get(1).copied().unwrap_or(""));
        for group in modules.split(';') {
            for (module, step) in group_entries(group, line)? {
                entries.push((module, layer * STEPS + step));
            }
        }
    }
    if entries.is_empty() {
        return Err(TableError::NoRows { src: src.into() });
    }
    Ok(entries)
}

/// `` `parent`: chain `` or a bare chain, as (module path, step).
fn group_entries(group: &str, line: usize) -> Result<Vec<(String, usize)>, TableError> {
    // A parent ends in "`:"; the `::` of a path has a name character before it.
    let (parent, chain) = match group.split_once("`:") {
        Some((head, chain)) => (Some(name(&format!("{head}`"), line)?), chain),
        None => (None, group),
    };
    let mut out = Vec::new();
    let mut steps = 0;
    for (step, names) in chain.split('→').enumerate() {
        for item in names.split(',') {
            let child = name(item, line)?;
            let path = match &parent {
                Some(p) => format!("{p}::{child}"),
                None if child == "crate" => String::new(),
                None => child,
            };
            out.push((path, step));
        }
        steps = step + 1;
    }
    if let Some(p) = parent {
        out.push((p, steps));
    }
    Ok(out)
}

/// The one backticked name of `item`.
fn name(item: &str, line: usize) -> Result<String, TableError> {
    let bad = || TableError::Module {
        line,
        item: item.trim().into(),
    };
    let inner = item.trim().strip_prefix('`').ok_or_else(bad)?;
    let inner = inner.strip_suffix('`').ok_or_else(bad)?;
    if inner.is_empty() || inner.contains(['`', ' ']) {
        return Err(bad());
    }
    Ok(inner.to_owned())
}

/// `cell` without its parenthesised comments.
pub fn uncommented(cell: &str) -> String {
    let mut depth = 0usize;
    cell.chars()
        .filter(|&c| {
            match c {
                '(' => depth += 1,
                ')' => {
                    depth = depth.saturating_sub(1);
                    return false;
                }
                _ => {}
            }
            depth == 0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "\
text
<!-- layers: crates/x/src -->

| layer | modules | what |
|---|---|---|
| 0 | `a`, `b` (+ `c`) | bottom |
| 1 | `sim`: `trace` → `law`, `inject`; `plan` | two groups |
| 2 | `crate` | the root |

after
";

    #[test]
    fn rows_give_ranks_by_layer_and_step() {
        let entries = read(DOC, "crates/x/src").unwrap();
        let ranks: Vec<(&str, usize)> = entries.iter().map(|(m, r)| (m.as_str(), *r)).collect();
        assert_eq!(
            ranks,
            [
                ("a", 0),
                ("b", 0),
                ("sim::trace", 1000),
                ("sim::law", 1001),
                ("sim::inject", 1001),
                ("sim", 1002),
                ("plan", 1000),
                ("", 2000),
            ]
        );
    }

    #[test]
    fn bad_tables_are_named_errors() {
        assert_eq!(
            read(DOC, "crates/y/src"),
            Err(TableError::NoMarker {
                src: "crates/y/src".into()
            })
        );
        let bad_layer = DOC.replace("| 2 |", "| two |");
        assert_eq!(
            read(&bad_layer, "crates/x/src"),
            Err(TableError::Layer {
                line: 8,
                cell: "two".into()
            })
        );
        let bad_name = DOC.replace("`b` (", "b (");
        assert_eq!(
            read(&bad_name, "crates/x/src"),
            Err(TableError::Module {
                line: 6,
                item: "b".into()
            })
        );
        let empty = "<!-- layers: crates/x/src -->\n| layer | modules | what |\n|---|---|---|\n";
        let err = read(empty, "crates/x/src").unwrap_err();
        assert_eq!(
            err.to_string(),
            "the layer table of crates/x/src has no rows"
        );
    }
}
