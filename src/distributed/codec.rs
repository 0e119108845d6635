//! Records on the wire: little-endian `u64` and scalars (as `f64`, exact
//! for `f32` and `f64`).

use crate::error::CommError;
use crate::real::{Real, lit, to_f64};
use nalgebra::SVector;

/// Appends records to a message.
#[derive(Debug, Default)]
pub(crate) struct Writer(pub Vec<u8>);

impl Writer {
    pub fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    pub fn real<T: Real>(&mut self, x: T) {
        self.0.extend_from_slice(&to_f64(x).to_le_bytes());
    }
    pub fn vector<T: Real, const D: usize>(&mut self, v: &SVector<T, D>) {
        for &c in v.iter() {
            self.real(c);
        }
    }
}

/// Reads the records of a message from rank `rank`.
#[derive(Debug)]
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    rank: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8], rank: usize) -> Self {
        Self { bytes, at: 0, rank }
    }
    pub fn is_done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    fn word(&mut self) -> Result<[u8; 8], CommError> {
        let end = self.at + 8;
        if end > self.bytes.len() {
            return Err(CommError::Malformed { rank: self.rank, bytes: self.bytes.len(), record: 8 });
        }
        let mut w = [0u8; 8];
        w.copy_from_slice(&self.bytes[self.at..end]);
        self.at = end;
        Ok(w)
    }
    pub fn u64(&mut self) -> Result<u64, CommError> {
        self.word().map(u64::from_le_bytes)
    }
    pub fn real<T: Real>(&mut self) -> Result<T, CommError> {
        self.word().map(|w| lit(f64::from_le_bytes(w)))
    }
    pub fn vector<T: Real, const D: usize>(&mut self) -> Result<SVector<T, D>, CommError> {
        let mut v = SVector::<T, D>::zeros();
        for c in v.iter_mut() {
            *c = self.real()?;
        }
        Ok(v)
    }
}
