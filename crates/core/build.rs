//! Tells the fixed-point multiply whether the target has a 32 × 32 → 64-bit multiply.
//!
//! Armv6-M and Armv8-M Baseline (Cortex-M0/M0+/M23) have only `muls` (32 × 32 → 32):
//! there the 64-bit product that `fixed` forms becomes a call to the software routine
//! `__aeabi_lmul`, and the core uses four 16 × 16 multiplies instead
//! (`src/scalar/fixed_point.rs`). Rust exposes no stable `target_feature` for this on
//! Arm, so the target name decides.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(ndo_smc_no_long_multiply)");
    println!("cargo::rerun-if-env-changed=TARGET");
    let target = std::env::var("TARGET").unwrap_or_default();
    if target.starts_with("thumbv6m") || target.starts_with("thumbv8m.base") {
        println!("cargo::rustc-cfg=ndo_smc_no_long_multiply");
    }
}
