//! Trace replay: the same inputs through the image in QEMU and through the host
//! build of the same step; the outputs must agree bit for bit.

use crate::board::{self, Board, Counter};
use crate::{calibrate, image, inputs};
use ndo_smc_pil_kernel::{INPUT_BYTES, Input, OUTPUT_BYTES, Output, placeholder_step};
use std::path::Path;

/// Output field names, for mismatch reports.
const FIELDS: [&str; 2] = ["y0", "y1"];

/// Replays `n` generated records on `board`; with `plugin`, also reports the
/// step's instruction counts (calibration overhead removed).
pub fn run(
    board: Board,
    image: &Path,
    n: usize,
    work: &Path,
    plugin: Option<&Path>,
) -> Result<(), String> {
    let xs = inputs::generate(n, 20_250_930);
    let input = work.join(format!("replay-{board}.in"));
    let output = work.join(format!("replay-{board}.out"));
    let bytes: Vec<u8> = xs.iter().flat_map(|x| x.to_bytes()).collect();
    std::fs::write(&input, bytes).map_err(|e| format!("cannot write {}: {e}", input.display()))?;
    let _ = std::fs::remove_file(&output);

    let counter = match plugin {
        Some(plugin) => {
            let m = image::markers(image)?;
            Some(Counter {
                plugin: plugin.to_owned(),
                begin: m.begin,
                end: m.end,
                out: work.join(format!("replay-{board}.counts")),
            })
        }
        None => None,
    };
    let started = std::time::Instant::now();
    let args = [
        "replay",
        &*input.display().to_string(),
        &*output.display().to_string(),
    ];
    let run = board::run(board, image, &args, counter.as_ref()).map_err(|e| e.to_string())?;
    let secs = started.elapsed().as_secs_f64();
    print!("{}", run.stdout);
    if !run.success {
        return Err(format!(
            "the image failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    let got = std::fs::read(&output).map_err(|e| format!("no output {}: {e}", output.display()))?;
    compare(&xs, &got)?;
    println!(
        "replay on {board}: {n} records bit-identical to the host build ({:.0} records/s incl. QEMU start)",
        n as f64 / secs
    );
    if let Some(c) = counter {
        let overhead = calibrate::overhead(board, image, plugin.unwrap_or(Path::new("")), work)?;
        let counts = calibrate::read_counts(&c.out)?;
        if counts.len() != n {
            return Err(format!(
                "expected {n} counted steps, the plugin saw {}",
                counts.len()
            ));
        }
        let net: Vec<u64> = counts.iter().map(|c| c.saturating_sub(overhead)).collect();
        let (min, max) = (net.iter().min(), net.iter().max());
        let mean = net.iter().sum::<u64>() as f64 / n as f64;
        println!(
            "step instructions on {board} (PLACEHOLDER step, marker overhead {overhead} removed): \
             min {} mean {mean:.1} max {}",
            min.unwrap_or(&0),
            max.unwrap_or(&0)
        );
    }
    Ok(())
}

/// Checks `got` (the image's output file) against the host build of the step.
pub fn compare(xs: &[Input], got: &[u8]) -> Result<(), String> {
    let (records, rest) = got.as_chunks::<OUTPUT_BYTES>();
    if !rest.is_empty() || records.len() != xs.len() {
        return Err(format!(
            "output holds {} bytes; expected {} records of {OUTPUT_BYTES} bytes (from {} input bytes)",
            got.len(),
            xs.len(),
            xs.len() * INPUT_BYTES
        ));
    }
    for (k, (x, bytes)) in xs.iter().zip(records).enumerate() {
        let target = Output::from_bytes(bytes);
        let host = placeholder_step(*x);
        for ((name, t), h) in FIELDS.iter().zip(target.0).zip(host.0) {
            if t.to_bits() != h.to_bits() {
                return Err(format!(
                    "first mismatch at step {k}, signal {name}: target {t:e} ({:#010x}), \
                     host {h:e} ({:#010x}), input {:?}",
                    t.to_bits(),
                    h.to_bits(),
                    x.0
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outputs(xs: &[Input]) -> Vec<u8> {
        xs.iter()
            .flat_map(|x| placeholder_step(*x).to_bytes())
            .collect()
    }

    #[test]
    fn identical_outputs_pass() {
        let xs = inputs::generate(100, 3);
        assert_eq!(compare(&xs, &outputs(&xs)), Ok(()));
    }

    #[test]
    fn a_one_ulp_difference_is_reported_with_step_and_signal() {
        let xs = inputs::generate(100, 3);
        let mut got = outputs(&xs);
        // Flip the lowest mantissa bit of y1 in record 42 (bytes 4..8, little-endian).
        let byte = 42 * OUTPUT_BYTES + 4;
        if let Some(b) = got.get_mut(byte) {
            *b ^= 1;
        }
        let err = compare(&xs, &got).err().unwrap_or_default();
        assert!(err.contains("step 42, signal y1"), "{err}");
    }

    #[test]
    fn a_short_file_is_an_error() {
        let xs = inputs::generate(10, 3);
        let got = outputs(&xs);
        assert!(compare(&xs, got.get(..got.len() - 1).unwrap_or_default()).is_err());
        assert!(compare(&xs, got.get(..got.len() - OUTPUT_BYTES).unwrap_or_default()).is_err());
    }
}
