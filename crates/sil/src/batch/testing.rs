//! What the tests of every batch job check the same way: the whole run's files and the
//! merged shards' files, byte for byte.

use std::path::Path;

/// The bytes of `dir/name`.
pub(crate) fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

/// Every file of `names` is in `whole` and `merged`, not empty, and the same bytes.
pub(crate) fn assert_same_bytes(whole: &Path, merged: &Path, names: &[&str]) {
    for name in names {
        let (a, b) = (read(whole, name), read(merged, name));
        assert!(!a.is_empty(), "{name} is empty");
        assert!(
            a == b,
            "{name} differs between the whole run and the merged shards"
        );
    }
}
