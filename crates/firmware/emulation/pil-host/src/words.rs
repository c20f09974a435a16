//! The images' output of three little-endian words per window (`period`, `estimator`).

/// The records of `bytes`, three words each; `what` names the output in the error.
pub fn triples(bytes: &[u8], what: &str) -> Result<Vec<[u32; 3]>, String> {
    if !bytes.len().is_multiple_of(12) {
        return Err(format!(
            "{what} output: {} bytes, not whole records",
            bytes.len()
        ));
    }
    let word = |c: &[u8]| u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    Ok(bytes
        .chunks_exact(12)
        .map(|r| [word(&r[0..4]), word(&r[4..8]), word(&r[8..12])])
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_are_little_endian_and_whole() {
        let mut b = Vec::new();
        for w in [1u32, 0x0203_0405, u32::MAX] {
            b.extend_from_slice(&w.to_le_bytes());
        }
        assert_eq!(triples(&b, "t"), Ok(vec![[1, 0x0203_0405, u32::MAX]]));
        assert!(
            triples(&b[..11], "t")
                .unwrap_err()
                .contains("t output: 11 bytes")
        );
    }
}
