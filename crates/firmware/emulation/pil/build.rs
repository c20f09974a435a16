//! Picks the board's memory map by target and links with cortex-m-rt's `link.x`.
//!
//! The map is copied to `OUT_DIR/memory.x`, which `link.x` includes. There is
//! deliberately no `memory.x` in the package root: the linker searches the package
//! root first, so such a file would silently win over the one chosen here.

use std::path::PathBuf;
use std::{env, fs, process::ExitCode};

/// Board memory maps by target triple: (target, map file, board).
const BOARDS: &[(&str, &str, &str)] = &[
    ("thumbv7em-none-eabihf", "memory-mps2-an386.x", "mps2-an386"),
    ("thumbv6m-none-eabi", "memory-microbit.x", "microbit"),
];

fn main() -> ExitCode {
    let target = env::var("TARGET").unwrap_or_default();
    let Some((_, map, board)) = BOARDS.iter().find(|(t, _, _)| *t == target) else {
        eprintln!(
            "ndo-smc-pil: no PIL board for target `{target}`; build with \
             `--target thumbv7em-none-eabihf` (mps2-an386) or `--target thumbv6m-none-eabi` (microbit)"
        );
        return ExitCode::FAILURE;
    };
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap_or_default());
    if let Err(e) = fs::copy(map, out.join("memory.x")) {
        eprintln!("ndo-smc-pil: cannot copy {map} to OUT_DIR: {e}");
        return ExitCode::FAILURE;
    }
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=--nmagic");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-env=PIL_BOARD={board}");
    // `pil_board = "mps2-an386"` gates what only that machine models (its watchdog).
    println!("cargo::rustc-check-cfg=cfg(pil_board, values(\"mps2-an386\", \"microbit\"))");
    println!("cargo:rustc-cfg=pil_board=\"{board}\"");
    println!("cargo:rerun-if-changed={map}");
    println!("cargo:rerun-if-changed=build.rs");
    ExitCode::SUCCESS
}
