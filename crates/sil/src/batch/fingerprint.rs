//! A fingerprint of everything that determines a batch's results, so that parts of
//! different batches are never merged.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fmt;

/// SHA-256 (hex) over named, length-prefixed fields; equal fingerprints mean the same
/// inputs, field by field.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Fingerprint(String);

impl fmt::Display for Fingerprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Collects the fields of a [`Fingerprint`].
#[derive(Debug, Clone, Default)]
pub struct FingerprintBuilder(Sha256);

impl FingerprintBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds field `name` with bytes `value`. Name and value are both length-prefixed, so
    /// no two different sequences of fields hash the same text.
    #[must_use]
    pub fn field(mut self, name: &str, value: impl AsRef<[u8]>) -> Self {
        for bytes in [name.as_bytes(), value.as_ref()] {
            self.0.update((bytes.len() as u64).to_le_bytes());
            self.0.update(bytes);
        }
        self
    }

    /// The fingerprint of the fields added.
    pub fn finish(self) -> Fingerprint {
        let digest = self.0.finalize();
        Fingerprint(digest.iter().map(|b| format!("{b:02x}")).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_fields_equal_fingerprints_and_any_change_shows() {
        let a = || {
            FingerprintBuilder::new()
                .field("runs", "6")
                .field("seed", "1")
        };
        assert_eq!(a().finish(), a().finish());
        assert_eq!(a().finish().to_string().len(), 64);
        let changed = [
            FingerprintBuilder::new()
                .field("runs", "7")
                .field("seed", "1"),
            FingerprintBuilder::new()
                .field("runs", "6")
                .field("seed", "2"),
            FingerprintBuilder::new()
                .field("seed", "1")
                .field("runs", "6"),
            // The boundary between name and value moves: still different.
            FingerprintBuilder::new()
                .field("runs6", "")
                .field("seed", "1"),
        ];
        for b in changed {
            assert_ne!(a().finish(), b.finish());
        }
    }
}
