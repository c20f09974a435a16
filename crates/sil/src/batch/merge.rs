//! Combining the parts of a batch: checked to be one batch, whole, each item once.

use super::fingerprint::Fingerprint;
use super::part::{Part, PartError, read_part};
use super::shard::Shard;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The items of a whole batch, in index order.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged<H, T> {
    /// The batch's fingerprint (every part's).
    pub fingerprint: Fingerprint,
    /// The header (every part's).
    pub header: H,
    /// Item `k`'s result at position `k`.
    pub items: Vec<T>,
}

/// Why parts do not make one whole batch.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No part was given.
    #[error("no part files given")]
    NoParts,
    /// A part cannot be read.
    #[error(transparent)]
    Part(#[from] PartError),
    /// Two parts of different batches (scenario, selection, run count or seed differ).
    #[error(
        "{} and {} are parts of different batches (fingerprint {first} vs {second}): \
         the scenario, the selection, the run count or the seed differ",
        first_file.display(), second_file.display()
    )]
    Fingerprint {
        /// The first part.
        first_file: PathBuf,
        /// Its fingerprint.
        first: Fingerprint,
        /// A part that differs.
        second_file: PathBuf,
        /// Its fingerprint.
        second: Fingerprint,
    },
    /// Two parts that disagree on the batch's item count.
    #[error(
        "{} has {first} items in all, {} has {second}",
        first_file.display(), second_file.display()
    )]
    Total {
        /// The first part.
        first_file: PathBuf,
        /// Its total.
        first: usize,
        /// A part that differs.
        second_file: PathBuf,
        /// Its total.
        second: usize,
    },
    /// Two parts whose headers differ although their fingerprints agree (an edited file).
    #[error(
        "{} and {} have the same fingerprint but different headers",
        first_file.display(), second_file.display()
    )]
    Header {
        /// The first part.
        first_file: PathBuf,
        /// A part that differs.
        second_file: PathBuf,
    },
    /// An item whose index its shard does not own.
    #[error(
        "{}: item {index} is not in shard {shard}'s items {}..{} of {total}",
        file.display(), range.start, range.end
    )]
    Foreign {
        /// The part.
        file: PathBuf,
        /// The item's index.
        index: usize,
        /// The part's shard.
        shard: Shard,
        /// The indices that shard owns.
        range: std::ops::Range<usize>,
        /// Items in the batch.
        total: usize,
    },
    /// The same item in two parts (a shard given twice, or two shardings mixed).
    #[error("item {index} is in both {} and {}", first_file.display(), second_file.display())]
    Duplicate {
        /// The item's index.
        index: usize,
        /// The part it was first seen in.
        first_file: PathBuf,
        /// The part it was seen in again.
        second_file: PathBuf,
    },
    /// Items that no part holds.
    #[error("{missing} of {total} items are missing ({detail})")]
    Missing {
        /// How many.
        missing: usize,
        /// Items in the batch.
        total: usize,
        /// The missing indices as ranges, and the shards that would hold them.
        detail: String,
    },
}

/// The gaps of `held` (sorted indices) in 0…total−1, as ranges.
fn gaps(held: impl Iterator<Item = usize>, total: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut next = 0;
    for k in held.chain(std::iter::once(total)) {
        if k > next {
            out.push(next..k);
        }
        next = k + 1;
    }
    out
}

/// The missing runs and the shards of `count` that would hold them, at most a few of each.
fn missing_detail(gaps: &[std::ops::Range<usize>], total: usize, count: usize) -> String {
    const SHOWN: usize = 8;
    let more = |n: usize| if n > SHOWN { ", …" } else { "" };
    let items: Vec<String> = gaps
        .iter()
        .take(SHOWN)
        .map(|g| {
            if g.len() == 1 {
                g.start.to_string()
            } else {
                format!("{}..{}", g.start, g.end)
            }
        })
        .collect();
    let mut shards: Vec<usize> = Vec::new();
    for g in gaps {
        let (Some(a), Some(b)) = (
            Shard::owner(g.start, total, count),
            Shard::owner(g.end - 1, total, count),
        ) else {
            continue;
        };
        for j in a.index..=b.index {
            if shards.last() != Some(&j) {
                shards.push(j);
            }
            if shards.len() > SHOWN {
                break;
            }
        }
        if shards.len() > SHOWN {
            break;
        }
    }
    let names: Vec<String> = shards
        .iter()
        .take(SHOWN)
        .map(|j| format!("{j}/{count}"))
        .collect();
    format!(
        "items {}{}; of {count} shards: {}{} missing",
        items.join(", "),
        more(gaps.len()),
        names.join(", "),
        more(shards.len())
    )
}

/// Merges parts already read, each with the file it came from (for the errors).
///
/// # Errors
/// No parts; different fingerprints, totals or headers; an item outside its shard's
/// range; an index in two parts; an index in none.
pub fn merge<H, T>(parts: Vec<(PathBuf, Part<H, T>)>) -> Result<Merged<H, T>, MergeError>
where
    H: Serialize,
{
    let mut parts = parts.into_iter();
    let (first_file, first) = parts.next().ok_or(MergeError::NoParts)?;
    let header_json = |h: &H| serde_json::to_value(h).ok();
    let first_header = header_json(&first.header);
    let (total, count) = (first.total, first.shard.count);
    let mut rest = Vec::new();
    for (file, part) in parts {
        if part.fingerprint != first.fingerprint {
            return Err(MergeError::Fingerprint {
                first_file,
                first: first.fingerprint,
                second_file: file,
                second: part.fingerprint,
            });
        }
        if part.total != total {
            return Err(MergeError::Total {
                first_file,
                first: total,
                second_file: file,
                second: part.total,
            });
        }
        if header_json(&part.header) != first_header {
            return Err(MergeError::Header {
                first_file,
                second_file: file,
            });
        }
        rest.push((file, part.shard, part.items));
    }
    let (fingerprint, header) = (first.fingerprint, first.header);
    // Sparse: memory follows the items the files hold, not the total they claim.
    let mut slots: BTreeMap<usize, (T, usize)> = BTreeMap::new();
    let mut files = Vec::new();
    for (n, (file, shard, items)) in std::iter::once((first_file, first.shard, first.items))
        .chain(rest)
        .enumerate()
    {
        let range = shard.items(total);
        for item in items {
            if !range.contains(&item.index) {
                return Err(MergeError::Foreign {
                    file,
                    index: item.index,
                    shard,
                    range,
                    total,
                });
            }
            if let Some((_, seen)) = slots.get(&item.index) {
                return Err(MergeError::Duplicate {
                    index: item.index,
                    first_file: files.get(*seen).cloned().unwrap_or_else(|| file.clone()),
                    second_file: file,
                });
            }
            slots.insert(item.index, (item.result, n));
        }
        files.push(file);
    }
    if slots.len() < total {
        let gaps = gaps(slots.keys().copied(), total);
        return Err(MergeError::Missing {
            missing: total - slots.len(),
            total,
            detail: missing_detail(&gaps, total, count),
        });
    }
    Ok(Merged {
        fingerprint,
        header,
        items: slots.into_values().map(|(t, _)| t).collect(),
    })
}

/// Reads the part files `paths` (of `kind`, in any order) and merges them.
///
/// # Errors
/// The first file that cannot be read, or what [`merge`] finds.
pub fn merge_files<H, T>(paths: &[impl AsRef<Path>], kind: &str) -> Result<Merged<H, T>, MergeError>
where
    H: Serialize + DeserializeOwned,
    T: DeserializeOwned,
{
    let parts = paths
        .iter()
        .map(|p| Ok((p.as_ref().to_path_buf(), read_part(p.as_ref(), kind)?)))
        .collect::<Result<Vec<_>, PartError>>()?;
    merge(parts)
}

#[cfg(test)]
mod tests;
