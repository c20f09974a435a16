//! `cargo xtask docs`: every shell block of `README.md` and `docs/*.md` that a reader is
//! told to run, run as written against this build, so that a command and its doc cannot
//! drift apart.
//!
//! Each file's blocks run in order, in one fresh folder (`target/doc-blocks/FILE/`,
//! with a copy of `scenarios/` and a link to `tools/`), each under `bash -euo
//! pipefail` with the project's binaries first on `PATH` (the SIL harness in release, the
//! board's client as the tests build it); `cargo xtask sil ARGS` there
//! runs `ndo-smc-sil ARGS`, as it does in the repository. A block fails if it exits
//! non-zero or its output lacks a text its markers expect ([`blocks`]). Whatever a
//! block left running in the background (`ndo-smc-ctl sim &`) is stopped with it.

mod blocks;

use crate::plan::Step;
use crate::run;
use blocks::{Action, Block};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// What runs before every block.
const PRELUDE: &str = "set -euo pipefail\nexec 2>&1\n\
cargo() {\n\
  if [ \"${1-}\" = xtask ] && [ \"${2-}\" = sil ]; then shift 2; ndo-smc-sil \"$@\"; return; fi\n\
  echo \"doc-test: only \\`cargo xtask sil\\` runs here, not cargo $*\" >&2; return 127\n\
}\n";

/// The step of `cargo xtask test`: the blocks, run with the binaries earlier steps built
/// (the SIL step's release `ndo-smc-sil`, the tests step's `ndo-smc-ctl`), so that none is
/// built again with another feature set.
pub fn steps() -> Vec<Step> {
    vec![Step::new(
        "the README's and docs' shell blocks, run as written",
        "cargo",
        &["xtask", "docs"],
    )]
}

/// The Markdown files whose blocks run: the README, then `docs/*.md` by name.
fn doc_files(root: &Path) -> Vec<PathBuf> {
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "md"))
                .collect()
        })
        .unwrap_or_default();
    docs.sort();
    std::iter::once(root.join("README.md"))
        .chain(docs)
        .collect()
}

/// The programs the blocks call, where they are built, and the command that builds each:
/// the SIL harness in release (it simulates), the board's client as the tests build it.
const PROGRAMS: [(&str, &str, &str); 2] = [
    (
        "ndo-smc-sil",
        "release",
        "cargo build --release -p ndo-smc-sil",
    ),
    (
        "ndo-smc-ctl",
        "debug",
        "cargo build -p ndo-smc-host --bin ndo-smc-ctl",
    ),
];

/// A folder of links to [`PROGRAMS`] (`target/doc-blocks/bin`), first on the blocks'
/// `PATH`; `Err` names a program not built and the command that builds it.
fn binaries(root: &Path) -> Result<PathBuf, String> {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let bin = root.join("target/doc-blocks/bin");
    std::fs::create_dir_all(&bin).map_err(|e| format!("{}: {e}", bin.display()))?;
    for (program, profile, build) in PROGRAMS {
        let built = target.join(profile).join(program);
        if !built.is_file() {
            return Err(format!("no {} ({build})", built.display()));
        }
        let link = bin.join(program);
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&built, &link)
            .map_err(|e| format!("{}: {e}", link.display()))?;
    }
    Ok(bin)
}

/// A fresh folder for `doc`'s blocks: `scenarios/` copied (a block may overwrite a
/// file there), `tools/` linked.
fn workdir(root: &Path, doc: &Path) -> std::io::Result<PathBuf> {
    let name = doc
        .strip_prefix(root)
        .unwrap_or(doc)
        .display()
        .to_string()
        .replace('/', "-");
    let dir = root.join("target/doc-blocks").join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::create_dir_all(dir.join("scenarios"))?;
    for entry in std::fs::read_dir(root.join("scenarios"))? {
        let path = entry?.path();
        if let Some(file) = path.file_name().filter(|_| path.is_file()) {
            std::fs::copy(&path, dir.join("scenarios").join(file))?;
        }
    }
    std::os::unix::fs::symlink(root.join("tools"), dir.join("tools"))?;
    Ok(dir)
}

/// Runs one block in `dir`; `Err` says why it failed, with its output.
fn run_block(block: &Block, expect: &[String], dir: &Path, bin: &Path) -> Result<(), String> {
    let script = dir.join(format!("block-{}.sh", block.line));
    let log = dir.join(format!("block-{}.log", block.line));
    std::fs::write(&script, format!("{PRELUDE}{}", block.text)).map_err(|e| e.to_string())?;
    let path = std::env::var("PATH").unwrap_or_default();
    // Output to a file, not a pipe: a background process of the block keeps a pipe
    // open after the block ends.
    let out = std::fs::File::create(&log).map_err(|e| e.to_string())?;
    let mut child = Command::new("bash")
        .arg(&script)
        .current_dir(dir)
        .env("PATH", format!("{}:{path}", bin.display()))
        .stdin(Stdio::null())
        .stdout(out)
        .process_group(0)
        .spawn()
        .map_err(|e| format!("could not start bash: {e}"))?;
    let status = child.wait().map_err(|e| e.to_string());
    // The block's own process group: whatever it started in the background.
    let _ = Command::new("kill")
        .args(["-TERM", "--", &format!("-{}", child.id())])
        .stderr(Stdio::null())
        .status();
    let output = std::fs::read_to_string(&log).unwrap_or_default();
    let status = status?;
    if !status.success() {
        return Err(format!("exited with {status}:\n{output}"));
    }
    let missing: Vec<&String> = expect.iter().filter(|e| !output.contains(*e)).collect();
    if !missing.is_empty() {
        return Err(format!(
            "the output lacks {}:\n{output}",
            missing
                .iter()
                .map(|m| format!("{m:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(())
}

/// `cargo xtask docs`: runs the blocks and prints one line per block; 1 if any block
/// failed or is unmarked.
pub fn run() -> u8 {
    let root = run::repo_root();
    let bin = match binaries(&root) {
        Ok(bin) => bin,
        Err(e) => {
            eprintln!("xtask docs: {e}");
            return 1;
        }
    };
    let started = Instant::now();
    let (mut ran, mut skipped, mut failed) = (0, 0, 0);
    for doc in doc_files(&root) {
        let shown = doc
            .strip_prefix(&root)
            .unwrap_or(&doc)
            .display()
            .to_string();
        let Ok(text) = std::fs::read_to_string(&doc) else {
            eprintln!("xtask docs: cannot read {shown}");
            failed += 1;
            continue;
        };
        let blocks = blocks::blocks(&text);
        let mut dir = None;
        for b in &blocks {
            let at = format!("{shown}:{}", b.line);
            match &b.action {
                Action::Skip(reason) => {
                    skipped += 1;
                    eprintln!("  skip  {at}: {reason}");
                }
                Action::Unmarked => {
                    failed += 1;
                    eprintln!(
                        "  FAIL  {at}: a shell block without a `<!-- doc-test: run -->` or \
                         `<!-- doc-test: skip REASON -->` line above it"
                    );
                }
                Action::Malformed(why) => {
                    failed += 1;
                    eprintln!("  FAIL  {at}: {why}");
                }
                Action::Run { expect } => {
                    if dir.is_none() {
                        match workdir(&root, &doc) {
                            Ok(d) => dir = Some(d),
                            Err(e) => {
                                failed += 1;
                                eprintln!("  FAIL  {at}: no working folder: {e}");
                                continue;
                            }
                        }
                    }
                    let Some(d) = dir.as_deref() else { continue };
                    let t = Instant::now();
                    match run_block(b, expect, d, &bin) {
                        Ok(()) => {
                            ran += 1;
                            eprintln!("  ok    {at} ({:.1} s)", t.elapsed().as_secs_f64());
                        }
                        Err(why) => {
                            failed += 1;
                            eprintln!("  FAIL  {at}: {why}");
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "xtask docs: {ran} blocks ran, {skipped} skipped (with their reason), {failed} failed, in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    u8::from(failed > 0)
}
