//! Instruction-counter calibration: blocks of known numbers of `nop`s between the
//! probe markers. Every count must be the fixed marker overhead plus exactly the
//! block's `nop` count; the overhead is then subtracted from step counts.

use crate::board::{self, Board, Counter};
use crate::image;
use ndo_smc_pil_kernel::calibration::{NOP_BLOCKS, REPEATS};
use std::path::Path;

/// Runs the calibration on `board`, checks it, and returns the marker overhead in
/// instructions.
pub fn overhead(board: Board, image: &Path, plugin: &Path, work: &Path) -> Result<u64, String> {
    let m = image::markers(image)?;
    let counter = Counter {
        plugin: plugin.to_owned(),
        begin: m.begin,
        end: m.end,
        out: work.join(format!("calibrate-{board}.counts")),
    };
    let _ = std::fs::remove_file(&counter.out);
    let run =
        board::run(board, image, &["calibrate"], Some(&counter)).map_err(|e| e.to_string())?;
    if !run.success {
        return Err(format!(
            "calibration image failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    if !run.stderr.contains("unmatched=0") {
        return Err(format!(
            "the plugin saw unpaired markers or did not report on {board}:\n{}",
            run.stderr
        ));
    }
    check(&read_counts(&counter.out)?)
}

/// Checks counts in run order: `REPEATS` empty windows, then `NOP_BLOCKS` ×
/// `REPEATS` (block-major). The empty windows must agree (the marker overhead,
/// returned); every block must count its `N = 0` block's instructions plus exactly
/// its `nop`s.
pub fn check(counts: &[u64]) -> Result<u64, String> {
    let expected = (NOP_BLOCKS.len() + 1) * REPEATS;
    if counts.len() != expected {
        return Err(format!(
            "expected {expected} counted windows, got {}",
            counts.len()
        ));
    }
    let (empty, blocks) = counts.split_at(REPEATS);
    let overhead = *empty.first().ok_or("no counts")?;
    if let Some(other) = empty.iter().find(|c| **c != overhead) {
        return Err(format!(
            "empty windows disagree: {overhead} and {other} instructions"
        ));
    }
    let base = *blocks.first().ok_or("no block counts")?;
    let nops = NOP_BLOCKS
        .iter()
        .flat_map(|n| std::iter::repeat_n(u64::from(*n), REPEATS));
    for (k, (got, n)) in blocks.iter().zip(nops).enumerate() {
        if *got != base + n {
            return Err(format!(
                "block {k} ({n} nops): counted {got} instructions, expected {base} + {n}"
            ));
        }
    }
    Ok(overhead)
}

/// Reads the plugin's per-pair counts (one decimal number per line).
pub fn read_counts(path: &Path) -> Result<Vec<u64>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("no counts in {}: {e}", path.display()))?;
    text.lines()
        .map(|l| {
            l.trim()
                .parse()
                .map_err(|_| format!("bad count `{l}` in {}", path.display()))
        })
        .collect()
}

/// An image under the instruction counter: the board it runs on, the plugin, the work
/// folder, and the image's marker overhead (from [`overhead`]).
#[derive(Clone, Copy)]
pub struct Counted<'a> {
    /// The emulated board.
    pub board: Board,
    /// The image.
    pub image: &'a Path,
    /// The counting plugin.
    pub plugin: &'a Path,
    /// Where the runs' files go.
    pub work: &'a Path,
    /// The marker overhead \[instructions\], subtracted from every count.
    pub overhead: u64,
}

impl Counted<'_> {
    /// Runs the image's `mode` with the instruction counter between its probe markers:
    /// the mode writes its records to `work/MODE-BOARD.out`, the plugin one count per
    /// probe window to `work/MODE-BOARD.counts`. Returns the records' bytes and the raw
    /// counts, after checking that the run succeeded and every begin had its end.
    ///
    /// # Errors
    /// The run failing or leaving a probe unmatched, or a file that cannot be read.
    pub fn run(&self, mode: &str) -> Result<(Vec<u8>, Vec<u64>), String> {
        let (board, work) = (self.board, self.work);
        let output = work.join(format!("{mode}-{board}.out"));
        let m = image::markers(self.image)?;
        let counter = Counter {
            plugin: self.plugin.to_owned(),
            begin: m.begin,
            end: m.end,
            out: work.join(format!("{mode}-{board}.counts")),
        };
        let _ = std::fs::remove_file(&counter.out);
        let o = output.display().to_string();
        let run = board::run(board, self.image, &[mode, &o], Some(&counter))
            .map_err(|e| e.to_string())?;
        if !run.success || !run.stderr.contains("unmatched=0") {
            return Err(format!(
                "{mode} run failed on {board}:\n{}{}",
                run.stdout, run.stderr
            ));
        }
        let bytes =
            std::fs::read(&output).map_err(|e| format!("cannot read {}: {e}", output.display()))?;
        Ok((bytes, read_counts(&counter.out)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Empty windows of `overhead`, blocks of `overhead + call + N`.
    fn ideal(overhead: u64) -> Vec<u64> {
        let call = 4;
        std::iter::repeat_n(overhead, REPEATS)
            .chain(
                NOP_BLOCKS
                    .iter()
                    .flat_map(|n| std::iter::repeat_n(overhead + call + u64::from(*n), REPEATS)),
            )
            .collect()
    }

    #[test]
    fn exact_counts_give_the_overhead() {
        assert_eq!(check(&ideal(5)), Ok(5));
    }

    #[test]
    fn one_extra_instruction_anywhere_fails() {
        for k in 0..ideal(5).len() {
            let mut c = ideal(5);
            if let Some(v) = c.get_mut(k) {
                *v += 1;
            }
            assert!(check(&c).is_err(), "block {k}");
        }
    }

    #[test]
    fn missing_blocks_fail() {
        let c = ideal(5);
        assert!(check(c.get(1..).unwrap_or_default()).is_err());
    }
}
