//! Replay records: fixed-size, little-endian `f32` fields, no header.
//!
//! An input file is a sequence of [`INPUT_BYTES`]-byte records; the image writes one
//! [`OUTPUT_BYTES`]-byte record per input record, in order. Little-endian on both
//! sides (Cortex-M and x86-64/aarch64 hosts are all little-endian, but the codec
//! does not rely on it).

/// Size of one input record in bytes (4 × `f32`).
pub const INPUT_BYTES: usize = 16;
/// Size of one output record in bytes (2 × `f32`).
pub const OUTPUT_BYTES: usize = 8;

/// One input record of the PLACEHOLDER step: four dimensionless `f32` values.
/// Replaced by the controller's per-step inputs when the `ndo-smc` step lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Input(pub [f32; 4]);

/// One output record of the PLACEHOLDER step: two dimensionless `f32` values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output(pub [f32; 2]);

impl Input {
    /// Decodes a record from its little-endian bytes.
    pub fn from_bytes(bytes: &[u8; INPUT_BYTES]) -> Self {
        let [f0, f1, f2, f3] = split4(bytes);
        Self([
            f32::from_le_bytes(f0),
            f32::from_le_bytes(f1),
            f32::from_le_bytes(f2),
            f32::from_le_bytes(f3),
        ])
    }

    /// Encodes the record as little-endian bytes.
    pub fn to_bytes(self) -> [u8; INPUT_BYTES] {
        let [a, b, c, d] = self.0.map(f32::to_le_bytes);
        join4([a, b, c, d])
    }
}

impl Output {
    /// Decodes a record from its little-endian bytes.
    pub fn from_bytes(bytes: &[u8; OUTPUT_BYTES]) -> Self {
        let (lo, hi) = bytes.split_at(4);
        let mut a = [0u8; 4];
        let mut b = [0u8; 4];
        a.copy_from_slice(lo);
        b.copy_from_slice(hi);
        Self([f32::from_le_bytes(a), f32::from_le_bytes(b)])
    }

    /// Encodes the record as little-endian bytes.
    pub fn to_bytes(self) -> [u8; OUTPUT_BYTES] {
        let [a, b] = self.0.map(f32::to_le_bytes);
        let mut out = [0u8; OUTPUT_BYTES];
        let (lo, hi) = out.split_at_mut(4);
        lo.copy_from_slice(&a);
        hi.copy_from_slice(&b);
        out
    }
}

fn split4(bytes: &[u8; 16]) -> [[u8; 4]; 4] {
    let (words, _) = bytes.as_chunks::<4>();
    let mut out = [[0u8; 4]; 4];
    for (o, w) in out.iter_mut().zip(words) {
        *o = *w;
    }
    out
}

fn join4(words: [[u8; 4]; 4]) -> [u8; 16] {
    let mut out = [0u8; 16];
    let (chunks, _) = out.as_chunks_mut::<4>();
    for (o, w) in chunks.iter_mut().zip(words) {
        *o = w;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_layout_is_little_endian_field_order() {
        // 1.0f32 = 0x3F80_0000, -2.0f32 = 0xC000_0000 (IEEE 754 binary32).
        let bytes = Input([1.0, -2.0, 0.0, -0.0]).to_bytes();
        assert_eq!(
            bytes,
            [0, 0, 0x80, 0x3F, 0, 0, 0, 0xC0, 0, 0, 0, 0, 0, 0, 0, 0x80]
        );
    }

    #[test]
    fn records_round_trip_bit_exactly() {
        let odd = [f32::MIN_POSITIVE / 8.0, f32::INFINITY, -f32::MAX, 1.0e-45];
        let x = Input(odd);
        let back = Input::from_bytes(&x.to_bytes());
        assert_eq!(x.0.map(f32::to_bits), back.0.map(f32::to_bits));
        let y = Output([f32::NEG_INFINITY, 3.5]);
        assert_eq!(Output::from_bytes(&y.to_bytes()), y);
        // 3.5f32 = 0x4060_0000.
        assert_eq!(y.to_bytes()[4..], [0, 0, 0x60, 0x40]);
    }
}
