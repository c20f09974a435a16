//! What the commands that run QEMU (`test`, `pil`, `budget`) check before anything
//! else: that `qemu-system-arm` is installed. It is a system package, so xtask
//! installs it only when it runs as root, and otherwise says how.

use crate::run;
use std::process::Command;

/// The exact command that installs QEMU on Debian, for when xtask cannot.
const QEMU_INSTALL: &str = "sudo apt-get update && sudo apt-get install -y qemu-system-arm";

/// Makes sure QEMU is there for `command`. `Err` is the exit status to stop with, the
/// reason already printed.
pub fn qemu(command: &str) -> Result<(), u8> {
    ensure_qemu().map_err(|e| {
        eprintln!("xtask {command}: {e}");
        1
    })
}

/// Makes sure `qemu-system-arm` is installed: if it is missing and this runs as
/// root, installs Debian's package; otherwise stops with the exact install command.
fn ensure_qemu() -> Result<(), String> {
    if run::succeeds("qemu-system-arm", &["--version"]) {
        return Ok(());
    }
    if !is_root() {
        return Err(format!(
            "qemu-system-arm is not installed; install it with:\n  {QEMU_INSTALL}"
        ));
    }
    eprintln!("xtask: qemu-system-arm is missing; installing Debian's package");
    for args in [&["update"][..], &["install", "-y", "qemu-system-arm"][..]] {
        let ok = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            return Err(format!(
                "`apt-get {}` failed; install QEMU with:\n  {QEMU_INSTALL}",
                args.join(" ")
            ));
        }
    }
    if run::succeeds("qemu-system-arm", &["--version"]) {
        Ok(())
    } else {
        Err("qemu-system-arm still does not run after installing it".into())
    }
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.status.success() && o.stdout.trim_ascii() == b"0")
}
