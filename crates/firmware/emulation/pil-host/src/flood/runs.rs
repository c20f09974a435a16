//! One run of the image's `flood` mode on a schedule, and what the check reads from it.

use super::schedule::Schedule;
use crate::board::{self, Board, Counter};
use crate::calibrate;
use crate::image;
use ndo_smc_pil_kernel::flood::{PERIOD_BYTES, TRAILER_WORDS};
use std::path::Path;

/// What one image run produced.
pub struct FloodRun {
    pub records: Vec<u8>,
    pub stack: u32,
    pub trailer: [u32; TRAILER_WORDS],
    pub counts: Vec<u64>,
}

/// The inputs every run of one check shares.
pub struct Setup<'a> {
    pub board: Board,
    pub image: &'a Path,
    pub plugin: &'a Path,
    pub work: &'a Path,
}

/// Runs `schedule` (named `name`) with `probe` (`tick` or `link`) between the markers.
pub fn run_once(
    setup: &Setup<'_>,
    name: &str,
    schedule: &Schedule,
    probe: &str,
) -> Result<FloodRun, String> {
    let Setup {
        board,
        image,
        plugin,
        work,
    } = *setup;
    let input = work.join(format!("flood-{board}-{name}.bin"));
    let output = work.join(format!("flood-{board}-{name}-{probe}.out"));
    std::fs::write(&input, schedule.to_bytes())
        .map_err(|e| format!("cannot write {}: {e}", input.display()))?;
    let m = image::markers(image)?;
    let counter = Counter {
        plugin: plugin.to_owned(),
        begin: m.begin,
        end: m.end,
        out: work.join(format!("flood-{board}-{name}-{probe}.counts")),
    };
    let _ = std::fs::remove_file(&counter.out);
    let (i, o) = (input.display().to_string(), output.display().to_string());
    let run = board::run(board, image, &["flood", &i, &o, probe], Some(&counter))
        .map_err(|e| e.to_string())?;
    if !run.success || !run.stderr.contains("unmatched=0") {
        return Err(format!(
            "flood run `{name}` ({probe}) failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    let bytes =
        std::fs::read(&output).map_err(|e| format!("cannot read {}: {e}", output.display()))?;
    let n = schedule.periods.len();
    if bytes.len() != n * PERIOD_BYTES + 4 * TRAILER_WORDS {
        return Err(format!(
            "flood output {}: {} bytes, expected {n} records and the trailer",
            output.display(),
            bytes.len()
        ));
    }
    let (records, tail) = bytes.split_at(n * PERIOD_BYTES);
    let mut trailer = [0u32; TRAILER_WORDS];
    for (t, c) in trailer.iter_mut().zip(tail.chunks_exact(4)) {
        *t = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    Ok(FloodRun {
        records: records.to_vec(),
        stack: crate::stack::parse(&run.stderr, "flood loop")?,
        trailer,
        counts: calibrate::read_counts(&counter.out)?,
    })
}

/// Net counts (marker overhead removed), one per period.
pub fn net(counts: &[u64], overhead: u64, periods: usize) -> Result<Vec<u64>, String> {
    if counts.len() != periods {
        return Err(format!(
            "expected {periods} windows, the plugin saw {}",
            counts.len()
        ));
    }
    Ok(counts.iter().map(|c| c.saturating_sub(overhead)).collect())
}

/// The first period whose records differ, with the word.
pub fn first_difference(a: &[u8], b: &[u8]) -> Option<(usize, usize)> {
    let k = a.iter().zip(b).position(|(x, y)| x != y)?;
    Some((k / PERIOD_BYTES, (k % PERIOD_BYTES) / 4))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_pil_kernel::flood::word;

    #[test]
    fn the_first_differing_record_word_is_named() {
        let a = vec![0u8; 3 * PERIOD_BYTES];
        let mut b = a.clone();
        b[2 * PERIOD_BYTES + 4 * word::FLAGS + 1] = 1;
        assert_eq!(first_difference(&a, &b), Some((2, word::FLAGS)));
        assert_eq!(first_difference(&a, &a), None);
    }

    #[test]
    fn a_missing_window_is_an_error() {
        assert_eq!(net(&[10, 12], 3, 2), Ok(vec![7, 9]));
        assert!(net(&[10], 3, 2).is_err());
    }
}
