//! Links with cortex-m-rt's `link.x` and defmt's `defmt.x`, using the board's memory map.
//!
//! `memory-stm32f405.x` is copied to `OUT_DIR/memory.x`, which `link.x` includes. There is
//! deliberately no `memory.x` in the package root: the linker searches there first, so
//! such a file would silently win over this one.

use std::path::PathBuf;
use std::{env, fs, process::ExitCode};

const MAP: &str = "memory-stm32f405.x";
const TARGET: &str = "thumbv7em-none-eabihf";

fn main() -> ExitCode {
    let target = env::var("TARGET").unwrap_or_default();
    if target != TARGET {
        eprintln!(
            "ndo-smc-board-stm32f405: builds only for `{TARGET}` (got `{target}`); build it \
             from crates/firmware/board-stm32f405, whose .cargo/config.toml selects the target"
        );
        return ExitCode::FAILURE;
    }
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap_or_default());
    if let Err(e) = fs::copy(MAP, out.join("memory.x")) {
        eprintln!("ndo-smc-board-stm32f405: cannot copy {MAP} to OUT_DIR: {e}");
        return ExitCode::FAILURE;
    }
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=--nmagic");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    println!("cargo:rerun-if-changed={MAP}");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=NDO_SMC_CONTROL_HZ");
    println!("cargo:rerun-if-env-changed=NDO_SMC_HSE_HZ");
    ExitCode::SUCCESS
}
