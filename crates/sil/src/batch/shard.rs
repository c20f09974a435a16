//! `--shard i/N`: which of N batch jobs this is, and which items it runs.
//!
//! Shards are numbered from 0, as batch schedulers number their tasks: a Kubernetes
//! indexed Job's `JOB_COMPLETION_INDEX` runs 0…N−1, and a Slurm job array started with
//! `--array=0-(N-1)` sets `SLURM_ARRAY_TASK_ID` to 0…N−1 (and `SLURM_ARRAY_TASK_COUNT` to
//! N), so `--shard $JOB_COMPLETION_INDEX/N` needs no arithmetic.
//!
//! Items are assigned in contiguous, balanced ranges (see [`Shard::items`]).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;
use std::str::FromStr;

/// One of `count` batch jobs, `index` ∈ 0…count−1 (also when read from a file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "RawShard")]
pub struct Shard {
    /// This job's number, from 0.
    pub index: usize,
    /// How many jobs share the work (≥ 1).
    pub count: usize,
}

/// A shard as written in a file, before its check.
#[derive(Deserialize)]
struct RawShard {
    index: usize,
    count: usize,
}

impl TryFrom<RawShard> for Shard {
    type Error = ShardError;

    fn try_from(r: RawShard) -> Result<Self, Self::Error> {
        Self::new(r.index, r.count)
    }
}

/// A `--shard` value that is not `i/N` with 0 ≤ i < N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// Not of the form `i/N`.
    #[error("--shard {0:?}: expected INDEX/COUNT, e.g. 0/4 for the first of four shards")]
    Form(String),
    /// The index or the count is not a whole number.
    #[error("--shard {text:?}: the {part} {value:?} is not a whole number ≥ 0")]
    Number {
        /// The whole value.
        text: String,
        /// `index` or `count`.
        part: &'static str,
        /// The part as given.
        value: String,
    },
    /// The count is 0.
    #[error("--shard {0:?}: the count must be at least 1")]
    ZeroCount(String),
    /// The index is not below the count.
    #[error(
        "--shard {text:?}: the index must be below the count {count} (shards are numbered \
         from 0: 0/{count} … {last}/{count})",
        last = count - 1
    )]
    IndexOutOfRange {
        /// The whole value.
        text: String,
        /// The count given.
        count: usize,
    },
}

impl Shard {
    /// The whole work as one shard (`0/1`).
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    ///
    /// # Errors
    /// `count` = 0 or `index` ≥ `count`.
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        let text = format!("{index}/{count}");
        if count == 0 {
            return Err(ShardError::ZeroCount(text));
        }
        if index >= count {
            return Err(ShardError::IndexOutOfRange { text, count });
        }
        Ok(Self { index, count })
    }

    /// The item indices of this shard among `total`: the contiguous range
    /// ⌊index·total/count⌋ … ⌊(index+1)·total/count⌋.
    ///
    /// Every index of 0…total−1 is in exactly one shard, and shard sizes differ by at most
    /// one. Contiguous rather than strided: a part file then holds one range, readable at
    /// a glance, and a generator of per-item random draws can start at the range's first
    /// item. Balance does not need striding, since every item costs about the same (items
    /// are independent random draws, with no trend along the index). With more shards
    /// than items some ranges are empty.
    pub fn items(&self, total: usize) -> Range<usize> {
        let at = |i: usize| {
            // u128: index·total cannot overflow for any usize.
            (i as u128 * total as u128 / self.count as u128) as usize
        };
        at(self.index)..at(self.index + 1)
    }

    /// The shard of `count` whose [`items`](Self::items) among `total` hold `item`
    /// (`None` when `item` ≥ `total` or `count` = 0).
    pub fn owner(item: usize, total: usize, count: usize) -> Option<Self> {
        if item >= total || count == 0 {
            return None;
        }
        // Shard j starts at ⌊j·total/count⌋ ≤ item ⟺ j·total < (item + 1)·count: the
        // owner is the largest such j, and it is below count since item < total.
        let j = ((item as u128 + 1) * count as u128 - 1) / total as u128;
        let j = j as usize;
        Some(Self { index: j, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| ShardError::Form(s.to_string()))?;
        let number = |part: &'static str, value: &str| {
            value
                .trim()
                .parse::<usize>()
                .map_err(|_| ShardError::Number {
                    text: s.to_string(),
                    part,
                    value: value.to_string(),
                })
        };
        let (index, count) = (number("index", i)?, number("count", n)?);
        Self::new(index, count).map_err(|e| match e {
            ShardError::ZeroCount(_) => ShardError::ZeroCount(s.to_string()),
            ShardError::IndexOutOfRange { count, .. } => ShardError::IndexOutOfRange {
                text: s.to_string(),
                count,
            },
            other => other,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_index_over_count_from_zero() {
        assert_eq!("0/4".parse::<Shard>(), Ok(Shard { index: 0, count: 4 }));
        assert_eq!("3/4".parse::<Shard>(), Ok(Shard { index: 3, count: 4 }));
        assert_eq!("0/1".parse::<Shard>(), Ok(Shard::WHOLE));
        assert_eq!(Shard { index: 2, count: 7 }.to_string(), "2/7");
    }

    #[test]
    fn bad_values_name_the_argument_and_the_fault() {
        let cases = [
            ("4/4", "index must be below the count 4"),
            ("5/4", "0/4 … 3/4"),
            ("0/0", "count must be at least 1"),
            ("a/b", "index \"a\" is not a whole number"),
            ("1/b", "count \"b\" is not a whole number"),
            ("-1/4", "index \"-1\""),
            ("3", "expected INDEX/COUNT"),
            ("", "expected INDEX/COUNT"),
        ];
        for (text, wanted) in cases {
            let e = text.parse::<Shard>().unwrap_err().to_string();
            assert!(e.starts_with("--shard"), "{text}: {e}");
            assert!(e.contains(wanted), "{text}: {e}");
        }
    }

    /// Every index in exactly one shard, sizes within one of each other, in order.
    #[test]
    fn shards_cover_every_item_once_and_balanced() {
        for total in [0, 1, 2, 5, 6, 7, 100, 101] {
            for count in 1..=9 {
                let ranges: Vec<_> = (0..count)
                    .map(|i| Shard::new(i, count).unwrap().items(total))
                    .collect();
                let all: Vec<usize> = ranges.iter().flat_map(Clone::clone).collect();
                assert_eq!(all, (0..total).collect::<Vec<_>>(), "{total} in {count}");
                let sizes: Vec<usize> = ranges.iter().map(ExactSizeIterator::len).collect();
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(hi - lo <= 1, "{total} in {count}: {sizes:?}");
            }
        }
    }

    #[test]
    fn a_shard_read_from_a_file_is_checked_too() {
        let ok: Shard = serde_json::from_str(r#"{"index":1,"count":2}"#).unwrap();
        assert_eq!(ok, Shard { index: 1, count: 2 });
        for bad in [r#"{"index":0,"count":0}"#, r#"{"index":2,"count":2}"#] {
            let e = serde_json::from_str::<Shard>(bad).unwrap_err().to_string();
            assert!(e.contains("--shard"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_owner_of_an_item_holds_it() {
        for total in [1, 2, 7, 100] {
            for count in 1..=9 {
                for item in 0..total {
                    let s = Shard::owner(item, total, count).unwrap();
                    assert!(s.items(total).contains(&item), "{item} of {total} in {s}");
                }
                assert_eq!(Shard::owner(total, total, count), None);
            }
        }
    }

    #[test]
    fn more_shards_than_items_leaves_some_empty() {
        let sizes: Vec<usize> = (0..5)
            .map(|i| Shard::new(i, 5).unwrap().items(2).len())
            .collect();
        assert_eq!(sizes.iter().sum::<usize>(), 2);
        assert_eq!(sizes.iter().filter(|&&n| n == 0).count(), 3);
    }
}
