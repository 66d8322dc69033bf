//! Reads a fuzz input: bytes, and values picked from tables of values a hostile host likes.
//! Past the end every read gives zeros, so every input decodes.

use std::ffi::c_int;

pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

/// Zeros, signs, the sample period and irregular steps, huge and tiny magnitudes, subnormals
/// and non-finite values.
pub const REALS: [f64; 32] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-4,
    2.5e-4,
    1.5e-4,
    3.7e-5,
    5e-5,
    1e-3,
    0.01,
    0.5,
    1000.0,
    1e6,
    -1e6,
    1e300,
    -1e300,
    1e-300,
    5e-324,
    f64::MAX,
    f64::MIN_POSITIVE,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e-12,
    1e-9,
    40.0,
    55.0,
    9.968,
    0.983,
    2.0,
    100.0,
];

pub const INTEGERS: [c_int; 12] = [
    0,
    1,
    2,
    3,
    -1,
    5,
    100,
    10_000,
    100_000,
    10_000_000,
    c_int::MAX,
    c_int::MIN,
];

impl<'a> Reader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Reader { data, pos: 0 }
    }
    pub fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }
    pub fn byte(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub fn bytes(&mut self, n: usize) -> &'a [u8] {
        let start = self.pos.min(self.data.len());
        let end = start.saturating_add(n).min(self.data.len());
        self.pos = end;
        &self.data[start..end]
    }
    pub fn rest(&mut self) -> &'a [u8] {
        self.bytes(usize::MAX)
    }
    /// `N` raw bytes, zero-padded past the end.
    pub(crate) fn raw<const N: usize>(&mut self) -> [u8; N] {
        let mut raw = [0u8; N];
        let got = self.bytes(N);
        raw[..got.len()].copy_from_slice(got);
        raw
    }
    /// Two bytes, little-endian.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.raw())
    }
    /// 0..32 picks a table value, 32..64 reads 8 raw bytes, above: a small number.
    pub fn real(&mut self) -> f64 {
        let b = self.byte();
        match b {
            0..=31 => REALS[b as usize],
            32..=63 => f64::from_le_bytes(self.raw()),
            _ => (b as f64 - 160.0) / 8.0,
        }
    }
    /// 0..12 picks a table value, 12..16 reads 4 raw bytes, above: a small number.
    pub fn integer(&mut self) -> c_int {
        let b = self.byte();
        match b {
            0..=11 => INTEGERS[b as usize],
            12..=15 => c_int::from_le_bytes(self.raw()),
            _ => b as c_int - 16,
        }
    }
    /// A value reference: mostly small (the FMUs' range), sometimes anything.
    pub fn value_reference(&mut self) -> u32 {
        let b = self.byte();
        if b == 255 {
            u32::MAX
        } else {
            (b % 48) as u32
        }
    }
    /// `n` value references.
    pub fn value_references(&mut self, n: usize) -> Vec<u32> {
        (0..n).map(|_| self.value_reference()).collect()
    }
}
