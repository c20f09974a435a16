//! The layer check: a module may use (through `crate::…`, `super::…` and `self::…`
//! paths) only modules of a lower layer, so that the imports of a crate form no
//! cycle and read downwards. Generic over the crate: give it a `src` folder and a
//! layer table.
//!
//! The source is tokenised (with `proc-macro2`), so comments and string literals are
//! not paths; items after `#[cfg(test)]` (test modules, test-only files) are left
//! out, as tests may use anything. A module's own inline `mod … { }` blocks are
//! followed, so `super::` there means what the compiler takes it to mean.

use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Module path prefix (`"plan"`, `"fw"`, `"report::figures"`; `""` is the crate
/// root) and its layer, lowest first.
pub type Layers<'a> = [(&'a str, usize)];

/// Every use of a module at the same layer as, or above, the module that uses it,
/// in the non-test code of the crate whose sources are in `src_dir`; also every
/// module that no entry of `layers` covers, and every file that cannot be read.
/// Empty when the crate keeps to its layers.
///
/// A module belongs to the longest entry of `layers` that is a prefix of its path
/// (by whole segments); `""` covers only what no other entry does. Uses between two
/// modules of the same entry are that entry's own business and are not checked.
pub fn layer_violations(src_dir: &Path, layers: &Layers) -> Vec<String> {
    // By file and line, one per entry used there (not one per item of a `use` group).
    let mut problems: BTreeMap<(String, usize, &str), String> = BTreeMap::new();
    let mut uses = Vec::new();
    let mut test_only = Vec::new();
    let mut modules = Vec::new();
    for file in rust_files(src_dir) {
        let shown = file
            .strip_prefix(src_dir)
            .unwrap_or(&file)
            .display()
            .to_string();
        let module = module_of(src_dir, &file);
        let tokens = match std::fs::read_to_string(&file) {
            Ok(text) => text.parse::<TokenStream>().map_err(|e| e.to_string()),
            Err(e) => Err(e.to_string()),
        };
        match tokens {
            Ok(tokens) => {
                let mut scan = Scan {
                    file: shown.clone(),
                    uses: &mut uses,
                    test_only: &mut test_only,
                };
                scan.items(tokens, &module);
            }
            Err(e) => {
                problems.insert((shown.clone(), 0, ""), format!("{shown}: cannot read: {e}"));
            }
        }
        modules.push((shown, module));
    }
    let is_test = |m: &[String]| test_only.iter().any(|t: &Vec<String>| m.starts_with(t));
    let in_no_layer = |m: &[String]| {
        entry_of(m, layers).is_none_or(|(prefix, _)| prefix.is_empty() && !m.is_empty())
    };
    for (file, module) in modules.iter().filter(|(_, m)| !is_test(m)) {
        if in_no_layer(module) {
            problems.insert(
                (file.clone(), 0, ""),
                format!("module `{}` is in no layer", display(module)),
            );
        }
    }
    for u in uses
        .iter()
        .filter(|u| !is_test(&u.from) && !in_no_layer(&u.from))
    {
        let (Some(from), Some(to)) = (entry_of(&u.from, layers), entry_of(&u.to, layers)) else {
            continue;
        };
        if from.0 != to.0 && to.1 >= from.1 {
            problems
                .entry((u.file.clone(), u.line, to.0))
                .or_insert_with(|| {
                    format!(
                        "{}:{}: `{}` (layer {}) uses `{}` (layer {}), which is not below it",
                        u.file,
                        u.line,
                        display(&u.from),
                        from.1,
                        u.path,
                        to.1
                    )
                });
        }
    }
    problems.into_values().collect()
}

/// The entry of `layers` that `module` belongs to.
fn entry_of<'a>(module: &[String], layers: &'a Layers) -> Option<&'a (&'a str, usize)> {
    layers
        .iter()
        .filter(|(prefix, _)| {
            let segments: Vec<&str> = prefix.split("::").filter(|s| !s.is_empty()).collect();
            module.len() >= segments.len() && module.iter().zip(&segments).all(|(m, s)| m == s)
        })
        .max_by_key(|(prefix, _)| prefix.split("::").filter(|s| !s.is_empty()).count())
}

fn display(module: &[String]) -> String {
    if module.is_empty() {
        "crate".to_owned()
    } else {
        module.join("::")
    }
}

/// One `crate::`/`super::`/`self::` path, resolved to segments from the crate root.
struct Use {
    file: String,
    line: usize,
    from: Vec<String>,
    to: Vec<String>,
    /// As written.
    path: String,
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The module a file defines: `main.rs`/`lib.rs` the root, `a/mod.rs` and `a.rs` `a`.
fn module_of(src_dir: &Path, file: &Path) -> Vec<String> {
    let rel = file
        .strip_prefix(src_dir)
        .unwrap_or(file)
        .with_extension("");
    let mut segments: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if segments.len() == 1 && matches!(segments[0].as_str(), "main" | "lib") {
        segments.clear();
    } else if segments.last().is_some_and(|s| s == "mod") {
        segments.pop();
    }
    segments
}

/// What one file's tokens contribute.
struct Scan<'a> {
    file: String,
    uses: &'a mut Vec<Use>,
    /// Modules declared under `#[cfg(test)]`.
    test_only: &'a mut Vec<Vec<String>>,
}

impl Scan<'_> {
    /// Scans a sequence of tokens in `module`.
    fn items(&mut self, tokens: TokenStream, module: &[String]) {
        let tokens: Vec<TokenTree> = tokens.into_iter().collect();
        let mut i = 0;
        while i < tokens.len() {
            match cfg_test_attribute(&tokens, i) {
                Some(CfgTest::Module) => {
                    self.test_only.push(module.to_vec());
                    return;
                }
                Some(CfgTest::Item(next)) => {
                    i = self.skip_item(&tokens, next, module);
                    continue;
                }
                None => {}
            }
            match &tokens[i] {
                TokenTree::Ident(id) if id == "mod" => {
                    if let (Some(TokenTree::Ident(name)), Some(TokenTree::Group(body))) =
                        (tokens.get(i + 1), tokens.get(i + 2))
                        && body.delimiter() == Delimiter::Brace
                    {
                        let mut inner = module.to_vec();
                        inner.push(name.to_string());
                        self.items(body.stream(), &inner);
                        i += 3;
                        continue;
                    }
                }
                TokenTree::Ident(id)
                    if matches!(id.to_string().as_str(), "crate" | "super" | "self")
                        && is_path_sep(&tokens, i + 1)
                        && !is_dollar(&tokens, i.wrapping_sub(1)) =>
                {
                    i = self.path(&tokens, i, module);
                    continue;
                }
                TokenTree::Group(g) => self.items(g.stream(), module),
                _ => {}
            }
            i += 1;
        }
    }

    /// Skips the item that starts at `i` (after its `#[cfg(test)]`): past further
    /// attributes to its `;` or its `{ … }`. A `mod name;` there is test-only.
    fn skip_item(&mut self, tokens: &[TokenTree], mut i: usize, module: &[String]) -> usize {
        while i < tokens.len() {
            match &tokens[i] {
                TokenTree::Ident(id) if id == "mod" => {
                    if let Some(TokenTree::Ident(name)) = tokens.get(i + 1) {
                        let mut inner = module.to_vec();
                        inner.push(name.to_string());
                        self.test_only.push(inner);
                    }
                }
                TokenTree::Punct(p) if p.as_char() == ';' => return i + 1,
                TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => return i + 1,
                _ => {}
            }
            i += 1;
        }
        i
    }

    /// Records the path that starts at `i` (`crate`, `super` or `self`, then `::`) and
    /// returns the index after it, a `use` group `{…}` included.
    fn path(&mut self, tokens: &[TokenTree], i: usize, module: &[String]) -> usize {
        let line = tokens[i].span().start().line;
        let mut to: Vec<String> = Vec::new();
        let mut written: Vec<String> = Vec::new();
        let mut j = i;
        // The leading `crate`, `self` and `super`s, each followed by `::`.
        while let Some(TokenTree::Ident(id)) = tokens.get(j) {
            let word = id.to_string();
            match word.as_str() {
                "crate" if j == i => to.clear(),
                "self" if j == i => to = module.to_vec(),
                "super" => {
                    if j == i {
                        to = module.to_vec();
                    }
                    to.pop();
                }
                _ => break,
            }
            written.push(word);
            if !is_path_sep(tokens, j + 1) {
                break;
            }
            j += 3;
        }
        let (segments, end) = segments_at(tokens, j);
        to.extend(segments.iter().cloned());
        written.extend(segments);
        match tokens.get(end) {
            Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                for item in use_group(g.stream()) {
                    let mut full = to.clone();
                    full.extend(item.iter().cloned());
                    let shown = written.iter().chain(&item).cloned().collect::<Vec<_>>();
                    self.record(line, module, full, shown.join("::"));
                }
                end + 1
            }
            _ => {
                self.record(line, module, to, written.join("::"));
                end
            }
        }
    }

    fn record(&mut self, line: usize, module: &[String], to: Vec<String>, path: String) {
        self.uses.push(Use {
            file: self.file.clone(),
            line,
            from: module.to_vec(),
            to,
            path,
        });
    }
}

/// `ident :: ident :: …` from `i`: the identifiers, and the index after them (at a
/// trailing `{…}` or `*` if there is one).
fn segments_at(tokens: &[TokenTree], mut i: usize) -> (Vec<String>, usize) {
    let mut segments = Vec::new();
    while let Some(TokenTree::Ident(id)) = tokens.get(i) {
        segments.push(id.to_string());
        i += 1;
        if !is_path_sep(tokens, i) {
            return (segments, i);
        }
        i += 2;
    }
    (segments, i)
}

/// The paths of a `use` group `{a, b::c, d::{e, self}, f as g, *}`, relative to it.
fn use_group(stream: TokenStream) -> Vec<Vec<String>> {
    let tokens: Vec<TokenTree> = stream.into_iter().collect();
    let mut paths = Vec::new();
    for item in tokens.split(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == ',')) {
        let (mut segments, end) = segments_at(item, 0);
        if segments.last().is_some_and(|s| s == "self") {
            segments.pop();
        }
        match item.get(end) {
            Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                for inner in use_group(g.stream()) {
                    let mut full = segments.clone();
                    full.extend(inner);
                    paths.push(full);
                }
            }
            _ => paths.push(segments),
        }
    }
    paths
}

/// `::` at `i`.
fn is_path_sep(tokens: &[TokenTree], i: usize) -> bool {
    matches!(
        (tokens.get(i), tokens.get(i + 1)),
        (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)))
            if a.as_char() == ':' && a.spacing() == Spacing::Joint && b.as_char() == ':'
    )
}

/// `$` at `i` (`$crate` in a macro is the macro's crate, not a module path).
fn is_dollar(tokens: &[TokenTree], i: usize) -> bool {
    matches!(tokens.get(i), Some(TokenTree::Punct(p)) if p.as_char() == '$')
}

/// A `#[cfg(test)]` attribute.
enum CfgTest {
    /// On the next item, which starts at this index.
    Item(usize),
    /// `#![cfg(test)]`: on the module it is in.
    Module,
}

/// The `#[cfg(test)]` or `#![cfg(test)]` attribute that starts at `i`, if any.
fn cfg_test_attribute(tokens: &[TokenTree], i: usize) -> Option<CfgTest> {
    let TokenTree::Punct(hash) = tokens.get(i)? else {
        return None;
    };
    if hash.as_char() != '#' {
        return None;
    }
    let inner = matches!(tokens.get(i + 1), Some(TokenTree::Punct(p)) if p.as_char() == '!');
    let at = if inner { i + 2 } else { i + 1 };
    let TokenTree::Group(attr) = tokens.get(at)? else {
        return None;
    };
    let text: String = attr.stream().to_string().split_whitespace().collect();
    if attr.delimiter() != Delimiter::Bracket || text != "cfg(test)" {
        return None;
    }
    Some(if inner {
        CfgTest::Module
    } else {
        CfgTest::Item(at + 1)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `files` (path, source) into a fresh folder.
    fn tree(files: &[(&str, &str)]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for (path, source) in files {
            let path = dir.path().join(path);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, source).unwrap();
        }
        dir
    }

    const LAYERS: &Layers = &[("", 9), ("a", 0), ("b", 1), ("c", 2)];

    /// A crate that keeps to [`LAYERS`], with upward paths only where they do not
    /// count: comments, strings, test code, `$crate`.
    const CLEAN: &[(&str, &str)] = &[
        ("lib.rs", "mod a;\nmod b;\nmod c;\npub use c::run;\n"),
        (
            "a.rs",
            "//! Uses nothing: not crate::b::g in a comment.\n\
             pub fn f() -> &'static str { \"crate::c::run\" }\n\
             macro_rules! m { () => { $crate::x } }\n\
             #[cfg(test)]\nmod tests { use crate::c::run; }\n\
             #[cfg(test)]\nmod fixture;\n",
        ),
        ("a/fixture.rs", "use crate::c::run;\n"),
        (
            "b.rs",
            "use crate::a::f;\npub fn g() -> &'static str { f() }\n",
        ),
        (
            "c/mod.rs",
            "use crate::{a, b::{self, g}};\nmod d;\n\
             pub fn run() { a::f(); g(); b::g(); self::d::h(); }\n",
        ),
        (
            "c/d.rs",
            "pub fn h() { super::super::a::f(); super::run; }\n",
        ),
    ];

    #[test]
    fn a_crate_that_keeps_to_its_layers_passes() {
        let dir = tree(CLEAN);
        assert_eq!(layer_violations(dir.path(), LAYERS), Vec::<String>::new());
    }

    #[test]
    fn a_use_of_a_higher_layer_is_found_once_per_line() {
        let mut files = CLEAN.to_vec();
        files[1] = (
            "a.rs",
            "pub fn f() {}\n\npub fn up() { crate::b::g(); }\n\
             use crate::b::{self, g as h};\n#[cfg(test)]\nmod fixture;\n",
        );
        let dir = tree(&files);
        assert_eq!(
            layer_violations(dir.path(), LAYERS),
            [
                "a.rs:3: `a` (layer 0) uses `crate::b::g` (layer 1), which is not below it",
                "a.rs:4: `a` (layer 0) uses `crate::b` (layer 1), which is not below it",
            ]
        );
    }

    #[test]
    fn a_use_group_an_inline_module_and_super_are_resolved() {
        let mut files = CLEAN.to_vec();
        files[1] = (
            "a.rs",
            "use crate::{c::run};\npub fn f() {}\n\
             mod inner { pub fn k() { super::super::b::g(); } }\n\
             #[cfg(test)]\nmod fixture;\n",
        );
        let dir = tree(&files);
        let found = layer_violations(dir.path(), LAYERS);
        assert_eq!(found.len(), 2, "{found:?}");
        assert!(
            found[0].contains("`a` (layer 0) uses `crate::c::run` (layer 2)"),
            "{found:?}"
        );
        assert!(
            found[1].contains("`a::inner` (layer 0) uses `super::super::b::g`"),
            "{found:?}"
        );
    }

    #[test]
    fn the_same_layer_counts_and_so_does_a_module_without_one() {
        let same: &Layers = &[("", 9), ("a", 0), ("b", 1), ("c", 1)];
        let dir = tree(CLEAN);
        let found = layer_violations(dir.path(), same);
        assert!(!found.is_empty());
        assert!(
            found
                .iter()
                .all(|p| p.contains("`c` (layer 1) uses `crate::b")),
            "{found:?}"
        );
        let mut files = CLEAN.to_vec();
        files.push(("e.rs", "pub fn e() {}\n"));
        let dir = tree(&files);
        assert_eq!(
            layer_violations(dir.path(), LAYERS),
            ["module `e` is in no layer"]
        );
    }
}
