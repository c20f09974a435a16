//! The firmware sub-table of the Faults section (PIL fault records).

use super::table::cell;
use crate::verdict::firmware::{RecordError, RecordFile};
use std::fmt::Write;
use std::path::Path;

/// The file's name for the report.
fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
}

/// The sub-table of the Faults section; `dir` is the folder `read` came from.
pub fn markdown(dir: &Path, read: &Result<Vec<RecordFile>, RecordError>) -> String {
    let mut md = String::from("#### Firmware faults (PIL on QEMU, from `cargo xtask pil`)\n\n");
    let _ = write!(
        md,
        "One row per case of the firmware's fault checks (UART flood on each board, watchdog \
         on mps2-an386; `docs/firmware.md`), read from `{}`, where `ndo-smc-pil-host \
         flood|watchdog --record` writes them. Reported, not enforced by `--check`: the PIL \
         steps fail `cargo xtask pil` on their own.\n\n",
        dir.display()
    );
    let files = match read {
        Err(e) => {
            let _ = writeln!(md, "_Folder unreadable: {}_", cell(&e.to_string()));
            return md;
        }
        Ok(files) if files.is_empty() => {
            let _ = writeln!(
                md,
                "_Not measured yet: run `cargo xtask pil` (no records in `{}`)._",
                dir.display()
            );
            return md;
        }
        Ok(files) => files,
    };
    let _ = writeln!(
        md,
        "| board | check | case | injected | response | criterion | result |\n\
         |---|---|---|---|---|---|---|"
    );
    let mut unreadable = Vec::new();
    let mut commands = Vec::new();
    for (path, r) in files {
        match r {
            Ok(rec) => {
                for c in &rec.cases {
                    let _ = writeln!(
                        md,
                        "| {} | {} | `{}` | {} | {} | {} | {} |",
                        cell(&rec.board),
                        cell(&rec.check),
                        cell(&c.name),
                        cell(&c.injected),
                        cell(&c.response),
                        cell(&c.criterion),
                        if c.pass { "pass" } else { "**FAIL**" }
                    );
                }
                commands.push(format!("`{}`: `{}`", file_name(path), cell(&rec.command)));
            }
            Err(e) => unreadable.push(cell(&e.to_string())),
        }
    }
    if !commands.is_empty() {
        let _ = writeln!(md, "\nWritten by: {}.", commands.join("; "));
    }
    for e in unreadable {
        let _ = writeln!(md, "\n_Record unreadable: {e}_");
    }
    md
}
