//! What the binary's tests share: running it, a fresh directory, paths as arguments.
// Each test crate uses some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `ndo-smc-sil ARGS…`, run to the end.
pub fn sil(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ndo-smc-sil"))
        .args(args)
        .output()
        .unwrap()
}

/// An empty directory of the temp dir, one per test name and process.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `p` as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The command succeeded, or its stderr is shown.
pub fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
