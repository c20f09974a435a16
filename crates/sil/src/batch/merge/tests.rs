//! Merging parts of a toy batch: item k's result is a value derived from k.

use super::*;
use crate::batch::fingerprint::FingerprintBuilder;
use crate::batch::part::{FORMAT_VERSION, Item, write_part};
use crate::test_util::scratch_dir;

const KIND: &str = "toy part";

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Header {
    label: String,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Res {
    x: f64,
    seed: u64,
}

/// Item k's result: a number with no short decimal form, and a full-width u64.
fn result(k: usize) -> Res {
    Res {
        x: (k as f64 + 0.1).sqrt() / 3.0,
        seed: u64::MAX - k as u64,
    }
}

fn fingerprint(runs: usize) -> Fingerprint {
    FingerprintBuilder::new()
        .field("runs", runs.to_string())
        .finish()
}

fn part(shard: Shard, total: usize, fp: Fingerprint) -> Part<Header, Res> {
    Part {
        kind: KIND.into(),
        format_version: FORMAT_VERSION,
        fingerprint: fp,
        shard,
        total,
        header: Header {
            label: "toy".into(),
        },
        items: shard
            .items(total)
            .map(|index| Item {
                index,
                result: result(index),
            })
            .collect(),
    }
}

/// Writes shards `which` of `count` of a `total`-item batch into `dir`; their paths.
fn write(dir: &Path, which: &[usize], count: usize, total: usize) -> Vec<PathBuf> {
    which
        .iter()
        .map(|&i| {
            let path = dir.join(format!("part-{i}-of-{count}.json"));
            let p = part(Shard::new(i, count).unwrap(), total, fingerprint(total));
            write_part(&path, &p).unwrap();
            path
        })
        .collect()
}

#[test]
fn parts_in_any_order_merge_to_the_items_in_index_order_bit_for_bit() {
    let dir = scratch_dir("merge-order");
    let paths = write(&dir, &[2, 0, 3, 1], 4, 10);
    let m: Merged<Header, Res> = merge_files(&paths, KIND).unwrap();
    assert_eq!(m.items, (0..10).map(result).collect::<Vec<_>>());
    assert_eq!(m.header.label, "toy");
    assert_eq!(m.fingerprint, fingerprint(10));
    for (k, r) in m.items.iter().enumerate() {
        assert_eq!(r.x.to_bits(), result(k).x.to_bits());
    }
}

#[test]
fn more_shards_than_items_gives_empty_parts_that_still_merge() {
    let dir = scratch_dir("merge-empty");
    let paths = write(&dir, &[4, 0, 1, 2, 3], 5, 2);
    let empty = paths
        .iter()
        .map(|p| read_part::<Header, Res>(p, KIND).unwrap())
        .filter(|p| p.items.is_empty())
        .count();
    assert_eq!(empty, 3);
    let m: Merged<Header, Res> = merge_files(&paths, KIND).unwrap();
    assert_eq!(m.items, vec![result(0), result(1)]);
}

#[test]
fn a_missing_shard_is_named_with_its_items() {
    let dir = scratch_dir("merge-missing");
    let paths = write(&dir, &[0, 2], 3, 9);
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Missing {
                missing: 3,
                total: 9,
                ..
            }
        ),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.contains("items 3..6") && text.contains("1/3 missing"),
        "{text}"
    );
}

#[test]
fn a_shard_given_twice_is_a_duplicate_naming_both_files() {
    let dir = scratch_dir("merge-duplicate");
    let mut paths = write(&dir, &[0, 1, 2], 3, 6);
    let copy = dir.join("copy-of-1.json");
    std::fs::copy(&paths[1], &copy).unwrap();
    paths.push(copy.clone());
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    match &e {
        MergeError::Duplicate {
            index,
            first_file,
            second_file,
        } => {
            assert_eq!(*index, 2);
            assert_eq!((first_file, second_file), (&paths[1], &copy));
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("item 2 is in both"), "{e}");
}

#[test]
fn parts_of_different_batches_are_refused() {
    let dir = scratch_dir("merge-fingerprint");
    let mut paths = write(&dir, &[0], 2, 6);
    let other = dir.join("other.json");
    let mut p = part(Shard::new(1, 2).unwrap(), 6, fingerprint(7));
    write_part(&other, &p).unwrap();
    paths.push(other.clone());
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    assert!(
        matches!(&e, MergeError::Fingerprint { second_file, .. } if *second_file == other),
        "{e:?}"
    );
    assert!(e.to_string().contains("different batches"), "{e}");

    // Same fingerprint, other total.
    p = part(Shard::new(1, 2).unwrap(), 8, fingerprint(6));
    write_part(&other, &p).unwrap();
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Total {
                first: 6,
                second: 8,
                ..
            }
        ),
        "{e:?}"
    );

    // Same fingerprint and total, edited header.
    p = part(Shard::new(1, 2).unwrap(), 6, fingerprint(6));
    p.header.label = "edited".into();
    write_part(&other, &p).unwrap();
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    assert!(matches!(e, MergeError::Header { .. }), "{e:?}");
}

#[test]
fn another_format_version_or_kind_is_refused_by_name() {
    let dir = scratch_dir("merge-version");
    let paths = write(&dir, &[0, 1], 2, 4);
    let text = std::fs::read_to_string(&paths[1]).unwrap();
    let wanted = format!("\"format_version\":{FORMAT_VERSION}");
    assert!(text.contains(&wanted), "{text}");
    std::fs::write(
        &paths[1],
        text.replace(
            &wanted,
            &format!("\"format_version\":{}", FORMAT_VERSION + 1),
        ),
    )
    .unwrap();
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    assert!(
        matches!(&e, MergeError::Part(PartError::Version { path, found, .. })
            if *path == paths[1] && *found == FORMAT_VERSION + 1),
        "{e:?}"
    );
    let e = merge_files::<Header, Res>(&paths[..1], "other part").unwrap_err();
    assert!(
        matches!(&e, MergeError::Part(PartError::Kind { .. })),
        "{e:?}"
    );
    let e = merge_files::<Header, Res>(&[dir.join("absent.json")], KIND).unwrap_err();
    assert!(e.to_string().contains("absent.json: cannot read"), "{e}");
    let e = merge_files::<Header, Res>(&Vec::<PathBuf>::new(), KIND).unwrap_err();
    assert!(matches!(e, MergeError::NoParts), "{e:?}");
}

#[test]
fn an_item_outside_its_shard_is_refused() {
    let dir = scratch_dir("merge-foreign");
    let mut paths = write(&dir, &[0], 2, 4);
    let mut p = part(Shard::new(1, 2).unwrap(), 4, fingerprint(4));
    p.items[0].index = 1;
    let path = dir.join("foreign.json");
    write_part(&path, &p).unwrap();
    paths.push(path);
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    assert!(matches!(e, MergeError::Foreign { index: 1, .. }), "{e:?}");
}

#[test]
fn a_part_is_made_from_its_shard_s_results_in_order() {
    let shard = Shard::new(1, 3).unwrap();
    let results: Vec<Res> = (3..6).map(result).collect();
    let header = Header {
        label: "toy".into(),
    };
    let p = Part::new(
        KIND,
        fingerprint(9),
        shard,
        9,
        header.clone(),
        results.clone(),
    )
    .unwrap();
    assert_eq!(p, part(shard, 9, fingerprint(9)));
    let e = Part::new(
        KIND,
        fingerprint(9),
        shard,
        9,
        header,
        results[..2].to_vec(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            PartError::Count {
                expected: 3,
                found: 2,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn a_result_json_cannot_hold_is_refused_when_written() {
    let dir = scratch_dir("merge-nan");
    let mut p = part(Shard::WHOLE, 3, fingerprint(3));
    p.items[2].result.x = f64::NAN;
    let path = dir.join("nan.json");
    let e = write_part(&path, &p).unwrap_err();
    assert!(
        matches!(e, PartError::NotRepresentable { index: 2, .. }),
        "{e:?}"
    );
    assert!(!path.exists());
}

#[test]
fn a_claimed_total_far_beyond_the_items_is_reported_not_allocated() {
    let dir = scratch_dir("merge-huge");
    let mut p = part(Shard::new(0, 2).unwrap(), 4, fingerprint(4));
    p.total = usize::MAX / 2;
    let path = dir.join("huge.json");
    write_part(&path, &p).unwrap();
    let e = merge_files::<Header, Res>(&[path], KIND).unwrap_err();
    assert!(matches!(e, MergeError::Missing { .. }), "{e:?}");
    assert!(e.to_string().contains("1/2 missing"), "{e}");
}

#[test]
fn the_missing_runs_of_many_shards_are_shortened() {
    let dir = scratch_dir("merge-many-missing");
    let paths = write(&dir, &[0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20], 21, 42);
    let e = merge_files::<Header, Res>(&paths, KIND).unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(
            e,
            MergeError::Missing {
                missing: 20,
                total: 42,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        text.contains("items 2..4, 6..8,") && text.contains("1/21, 3/21,"),
        "{text}"
    );
    assert!(text.ends_with(", … missing)"), "{text}");
}
