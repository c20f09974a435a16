//! Little-endian 32-bit words to and from bytes, without indexing (nothing here can
//! panic: short inputs leave the missing words zero, which callers never pass).

/// The first `W` little-endian words of `bytes`.
pub(crate) fn words<const W: usize>(bytes: &[u8]) -> [u32; W] {
    let (chunks, _) = bytes.as_chunks::<4>();
    let mut out = [0u32; W];
    for (o, c) in out.iter_mut().zip(chunks) {
        *o = u32::from_le_bytes(*c);
    }
    out
}

/// `words` as `B` little-endian bytes (`B = 4·W`; extra words are dropped).
pub(crate) fn bytes<const B: usize>(words: &[u32]) -> [u8; B] {
    let mut out = [0u8; B];
    let (chunks, _) = out.as_chunks_mut::<4>();
    for (c, w) in chunks.iter_mut().zip(words) {
        *c = w.to_le_bytes();
    }
    out
}
