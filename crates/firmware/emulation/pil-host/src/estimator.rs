//! The speed estimator on the emulated cores (`<image> estimator`, `pil/src/estimator.rs`):
//! runs the image once under the instruction-count plugin, checks every estimate against
//! the host's own run of the same code bit for bit, and gives the instruction counts per
//! run (one call, both wheels) for the budget.

use crate::calibrate::Counted;
use crate::stats::Stats;
use ndo_smc::I16F16;
use ndo_smc_pil_kernel::estimator::{RUNS, STEPS, run};
use ndo_smc_pil_kernel::{ScalarKind, Unmeasured};

/// The host's estimates of run `i` of [`RUNS`], as the image writes them.
fn host_words(i: usize) -> Result<Vec<[u32; 2]>, String> {
    let r = RUNS.get(i).ok_or("no such run")?;
    let mut words = Vec::with_capacity(STEPS as usize);
    let mut out = |w: [u32; 2]| -> Result<(), ndo_smc::ConfigError> {
        words.push(w);
        Ok(())
    };
    match r.scalar {
        ScalarKind::F32 => run::<f32, _, _>(r.kind, &mut Unmeasured, &mut out),
        ScalarKind::I16F16 => run::<I16F16, _, _>(r.kind, &mut Unmeasured, &mut out),
    }
    .map_err(|e| format!("estimator: {e}"))?;
    Ok(words)
}

/// Checks the image's records (run number, two words each) against the host's runs.
fn check(bytes: &[u8]) -> Result<Vec<usize>, String> {
    let records: Vec<(u32, [u32; 2])> = crate::words::triples(bytes, "estimator")?
        .into_iter()
        .map(|[n, a, b]| (n, [a, b]))
        .collect();
    let steps = STEPS as usize;
    if records.len() != RUNS.len() * steps {
        return Err(format!(
            "estimator: {} steps recorded, expected {}",
            records.len(),
            RUNS.len() * steps
        ));
    }
    let mut runs = Vec::with_capacity(records.len());
    for (i, chunk) in records.chunks(steps).enumerate() {
        let host = host_words(i)?;
        for (k, ((n, got), want)) in chunk.iter().zip(&host).enumerate() {
            if *n as usize != i {
                return Err(format!("estimator: step {k} of run {i} is marked run {n}"));
            }
            if got != want {
                return Err(format!(
                    "estimator {:?} {:?}: step {k} differs from the host: {got:08x?} vs {want:08x?}",
                    RUNS[i].kind, RUNS[i].scalar
                ));
            }
        }
        runs.extend(std::iter::repeat_n(i, steps));
    }
    Ok(runs)
}

/// Runs the image's `estimator` mode; returns the statistics of each run of [`RUNS`],
/// marker `overhead` removed.
pub fn measure(image: &Counted<'_>) -> Result<Vec<Stats>, String> {
    let overhead = image.overhead;
    let (bytes, counts) = image.run("estimator")?;
    let runs = check(&bytes)?;
    if counts.len() != runs.len() {
        return Err(format!(
            "estimator: {} steps recorded, the plugin counted {}",
            runs.len(),
            counts.len()
        ));
    }
    (0..RUNS.len())
        .map(|i| {
            let c: Vec<u64> = runs
                .iter()
                .zip(&counts)
                .filter(|(r, _)| **r == i)
                .map(|(_, c)| *c)
                .collect();
            Stats::of(&c, overhead, STEPS as usize)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn records() -> Vec<u8> {
        let mut bytes = Vec::new();
        for i in 0..RUNS.len() {
            for w in host_words(i).unwrap() {
                for x in [i as u32, w[0], w[1]] {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        bytes
    }

    #[test]
    fn the_hosts_own_estimates_pass_and_one_changed_bit_fails() {
        let good = records();
        assert_eq!(check(&good).unwrap().len(), RUNS.len() * STEPS as usize);
        let mut bad = good.clone();
        bad[12 * 700 + 4] ^= 1;
        assert!(check(&bad).unwrap_err().contains("differs"));
        assert!(check(&good[..good.len() - 12]).is_err());
        assert!(check(&good[..good.len() - 1]).is_err());
    }
}
