//! One batch job, whole or one shard, and its merge: the one shard rule ([`Shard`]), the
//! one part-file format ([`Part`]) and the one merge ([`merge_files`]) for every kind of
//! batch (the sweep, the evaluation).
//!
//! A batch's items are a lazy, seekable sequence ([`Items`]): item i is built from its
//! index (its seed) when the rayon pool schedules it and dropped once scored, so memory
//! holds the small per-item records and nothing that grows with a member's run.

use super::error::BatchError;
use super::fingerprint::Fingerprint;
use super::merge::merge_files;
use super::part::{Item, Part, write_part};
use super::shard::Shard;
use crate::progress;
use crate::verdict::error::VerdictError;
use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A seekable sequence of independent items, each built and scored from its index alone.
pub trait Items: Sync {
    /// One item's result: a small record (draw and metrics), kept until the end.
    type Output: Send;

    /// Items in the whole sequence.
    fn total(&self) -> usize;

    /// Item `index` (0…total−1) built and scored; the same bits whatever else runs.
    ///
    /// # Errors
    /// A run that cannot be made or scored.
    fn item(&self, index: usize) -> Result<Self::Output, VerdictError>;
}

/// Items `range` of `items` on the rayon pool, results in index order. Item i is built
/// when scheduled and dropped once scored; a bar labelled `bar` shows on a terminal.
///
/// # Errors
/// The first item (in index order) that fails.
pub fn scored<I: Items + ?Sized>(
    items: &I,
    range: Range<usize>,
    bar: Option<&'static str>,
) -> Result<Vec<I::Output>, VerdictError> {
    let shown = bar.map(|label| progress::bar(range.len() as u64, label));
    let results = range
        .into_par_iter()
        .map(|i| {
            let _tick = shown.as_ref().map(progress::IncOnDrop);
            items.item(i)
        })
        .collect();
    if let Some(b) = shown {
        b.finish_and_clear();
    }
    results
}

/// A batch whose items can be split into shards, written as part files and merged.
pub trait Job: Items<Output: Serialize + DeserializeOwned> {
    /// What the outputs need besides the items: the same in every part.
    type Header: Serialize + DeserializeOwned;
    /// The whole run's summary (per controller, per set).
    type Summary;

    /// `kind` of the part files (e.g. `ndo-smc-sil sweep part`).
    const PART_KIND: &'static str;
    /// The part file's name before `-part-I-of-N.json` (e.g. `sweep`).
    const STEM: &'static str;
    /// The progress bar's label, `None` for none.
    const BAR: Option<&'static str> = None;

    /// Everything that determines the results; parts merge only when these are equal.
    fn fingerprint(&self) -> Fingerprint;

    /// The header of every part and of the whole run's files.
    fn header(&self) -> Self::Header;

    /// What item 0 is called outside the batch (e.g. the first selected member's
    /// ensemble index); the written ranges are offset by it.
    fn first(header: &Self::Header) -> usize {
        let _ = header;
        0
    }

    /// Writes the whole run's files in `out` from every item's result, in index order
    /// (the whole run and the merge both end here).
    ///
    /// # Errors
    /// A file that cannot be formatted or written.
    fn write(
        out: &Path,
        fingerprint: &Fingerprint,
        header: &Self::Header,
        results: &[Self::Output],
    ) -> Result<Written<Self::Summary>, BatchError>;
}

/// What a batch command (whole, one shard, or the merge) wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written<S> {
    /// The files, in the order written.
    pub files: Vec<PathBuf>,
    /// The items this command ran or merged, as [`Job::first`] names them.
    pub items: Range<usize>,
    /// Items in the whole batch.
    pub total: usize,
    /// The whole run's summary (empty for a shard).
    pub summary: Vec<S>,
}

/// The name of shard `s`'s part file of a `J` batch: `STEM-part-I-of-N.json`.
pub fn part_file_name<J: Job>(s: Shard) -> String {
    format!("{}-part-{}-of-{}.json", J::STEM, s.index, s.count)
}

/// Runs the items of `shard` (all of them for `None`) of `job`. Whole: [`Job::write`]
/// writes the whole run's files in `out`. A shard: writes its part file in `out`.
///
/// # Errors
/// An item that cannot run, or a file that cannot be written.
pub fn run<J: Job>(
    job: &J,
    shard: Option<Shard>,
    out: &Path,
) -> Result<Written<J::Summary>, BatchError> {
    let total = job.total();
    let range = shard.unwrap_or(Shard::WHOLE).items(total);
    let results = scored(job, range.clone(), J::BAR)?;
    let fingerprint = job.fingerprint();
    let header = job.header();
    let Some(shard) = shard else {
        return J::write(out, &fingerprint, &header, &results);
    };
    let first = J::first(&header);
    let part = Part::new(J::PART_KIND, fingerprint, shard, total, header, results)?;
    let path = out.join(part_file_name::<J>(shard));
    write_part(&path, &part)?;
    Ok(Written {
        files: vec![path],
        items: first + range.start..first + range.end,
        total,
        summary: Vec::new(),
    })
}

/// Merges the `J` part files `parts` (any order) and writes what the whole run writes.
///
/// # Errors
/// Parts that do not make one whole batch, or a failed write.
pub fn merge<J: Job>(parts: &[PathBuf], out: &Path) -> Result<Written<J::Summary>, BatchError> {
    let m = merge_files::<J::Header, J::Output>(parts, J::PART_KIND)?;
    J::write(out, &m.fingerprint, &m.header, &m.items)
}

/// `results` numbered from 0 as [`Item`]s, for a whole run's JSON file.
pub fn numbered<T>(results: &[T]) -> Vec<Item<&T>> {
    results
        .iter()
        .enumerate()
        .map(|(index, result)| Item { index, result })
        .collect()
}

/// `value` as pretty JSON with a final newline, written atomically to `out/file`.
///
/// # Errors
/// Formatting or writing fails.
pub fn write_json(
    out: &Path,
    file: &'static str,
    value: &impl Serialize,
) -> Result<PathBuf, BatchError> {
    let mut text =
        serde_json::to_string_pretty(value).map_err(|source| BatchError::Json { file, source })?;
    text.push('\n');
    let path = out.join(file);
    crate::output::write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests;
