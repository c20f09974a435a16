//! A toy job: items built lazily (never more alive than threads), and shards merged into
//! the whole run's bytes.

use super::*;
use crate::batch::testing::assert_same_bytes;
use crate::batch::{FingerprintBuilder, MergeError, PartError};
use crate::test_util::scratch_dir;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Item i is i² (a record of one number); counts how many items are being built at once.
struct Squares {
    total: usize,
    alive: AtomicUsize,
    most_alive: AtomicUsize,
}

impl Squares {
    fn new(total: usize) -> Self {
        Self {
            total,
            alive: AtomicUsize::new(0),
            most_alive: AtomicUsize::new(0),
        }
    }
}

impl Items for Squares {
    type Output = u64;

    fn total(&self) -> usize {
        self.total
    }

    fn item(&self, index: usize) -> Result<u64, VerdictError> {
        let now = self.alive.fetch_add(1, Ordering::SeqCst) + 1;
        self.most_alive.fetch_max(now, Ordering::SeqCst);
        // A member's run: a buffer that lives only while the item is scored.
        let run = vec![index as u64; 256];
        let out = run[0] * run[255];
        self.alive.fetch_sub(1, Ordering::SeqCst);
        Ok(out)
    }
}

impl Job for Squares {
    type Header = String;
    type Summary = u64;
    const PART_KIND: &'static str = "squares part";
    const STEM: &'static str = "squares";

    fn fingerprint(&self) -> Fingerprint {
        FingerprintBuilder::new()
            .field("total", self.total.to_string())
            .finish()
    }

    fn header(&self) -> String {
        "squares".into()
    }

    fn write(
        out: &Path,
        fingerprint: &Fingerprint,
        header: &String,
        results: &[u64],
    ) -> Result<Written<u64>, BatchError> {
        let value = serde_json::json!({ "fingerprint": fingerprint, "header": header, "items": numbered(results) });
        let path = write_json(out, "squares.json", &value)?;
        Ok(Written {
            files: vec![path],
            items: 0..results.len(),
            total: results.len(),
            summary: vec![results.iter().sum()],
        })
    }
}

#[test]
fn items_are_built_when_scheduled_never_more_at_once_than_threads() {
    let job = Squares::new(20_000);
    let all = scored(&job, 0..job.total, None).unwrap();
    assert_eq!(all.len(), 20_000);
    assert_eq!(all[141], 141 * 141);
    let most = job.most_alive.load(Ordering::SeqCst);
    assert!(
        (1..=rayon::current_num_threads()).contains(&most),
        "{most} items alive at once on {} threads",
        rayon::current_num_threads()
    );
}

#[test]
fn shards_merged_write_the_whole_run_s_bytes_and_a_foreign_kind_is_refused() {
    let dir = scratch_dir("batch-job");
    let job = Squares::new(7);
    let whole = run(&job, None, &dir.join("whole")).unwrap();
    assert_eq!(whole.summary, vec![(0..7u64).map(|i| i * i).sum::<u64>()]);
    let parts: Vec<PathBuf> = [2, 0, 1]
        .into_iter()
        .map(|i| {
            let w = run(&job, Some(Shard::new(i, 3).unwrap()), &dir).unwrap();
            assert!(w.summary.is_empty());
            w.files[0].clone()
        })
        .collect();
    assert!(parts[0].ends_with("squares-part-2-of-3.json"), "{parts:?}");
    let merged = merge::<Squares>(&parts, &dir.join("merged")).unwrap();
    assert_eq!(merged.summary, whole.summary);
    assert_same_bytes(&dir.join("whole"), &dir.join("merged"), &["squares.json"]);

    let e = merge::<crate::sweep::SweepJob>(&parts, &dir.join("no")).unwrap_err();
    assert!(
        matches!(
            e,
            BatchError::Merge(MergeError::Part(PartError::Kind { .. }))
        ),
        "{e}"
    );
}
