//! Serialized FMUstate format, and the reader/writer models use for their part.
//!
//! Layout (little endian):
//! `magic[8] | frame version u32 | model state version u32 |
//!  model guid (u32 length + UTF-8) | payload length u64 | payload |
//!  FNV-1a 64 checksum of all bytes before it`.
//! The frame version is this layer's; the model state version is the model's
//! ([`crate::Model::STATE_VERSION`]), bumped whenever its payload layout changes.
//! Any mismatch (foreign magic, other version, other model, truncated, extra bytes,
//! wrong checksum, malformed payload) is an error, never a crash.

use crate::ModelError;

/// A [`ModelError::CorruptState`].
fn corrupt(message: impl Into<String>) -> ModelError {
    ModelError::CorruptState(message.into())
}

/// First eight bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"RSFMI2ST";
/// Current frame version (3: the model's state version follows the frame version).
pub const FORMAT_VERSION: u32 = 3;

/// FNV-1a, 64 bit (offset basis and prime from the FNV specification).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes
        .iter()
        .fold(OFFSET_BASIS, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

/// Appends plain values to a byte buffer.
#[derive(Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// An empty writer.
    pub fn new() -> Writer {
        Writer::default()
    }
    /// Append a u8.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    /// Append a bool as one byte.
    pub fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    /// Append a u32.
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Append a u64.
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Append an f64 (bit exact).
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// Append a slice of f64 with its length.
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        v.iter().for_each(|x| self.f64(*x));
    }
    /// Append a string with its length.
    pub fn str(&mut self, v: &str) {
        self.u32(v.len() as u32);
        self.buf.extend_from_slice(v.as_bytes());
    }
    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads plain values back; every read checks the remaining length.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `buf`.
    pub fn new(buf: &'a [u8]) -> Reader<'a> {
        Reader { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], ModelError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|e| *e <= self.buf.len())
            .ok_or_else(|| corrupt(format!("truncated at byte {} (wanted {n} more)", self.pos)))?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    /// Read a u8.
    pub fn u8(&mut self) -> Result<u8, ModelError> {
        Ok(self.take(1)?[0])
    }
    /// Read a bool (0 or 1 only).
    pub fn bool(&mut self) -> Result<bool, ModelError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(corrupt(format!("invalid boolean byte {b}"))),
        }
    }
    /// Read a u32.
    pub fn u32(&mut self) -> Result<u32, ModelError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    /// Read a u64.
    pub fn u64(&mut self) -> Result<u64, ModelError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    /// Read an f64.
    pub fn f64(&mut self) -> Result<f64, ModelError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// Read exactly `out.len()` f64 written by [`Writer::f64s`].
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        let n = self.u64()?;
        if n != out.len() as u64 {
            return Err(corrupt(format!("expected {} values, found {n}", out.len())));
        }
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Ok(())
    }
    /// Read a string written by [`Writer::str`].
    pub fn string(&mut self) -> Result<String, ModelError> {
        let n = self.u32()? as usize;
        let b = self.take(n)?;
        String::from_utf8(b.to_vec()).map_err(|_| corrupt("invalid UTF-8 in string"))
    }
    /// Error unless every byte was consumed.
    pub fn finish(&self) -> Result<(), ModelError> {
        if self.pos == self.buf.len() {
            Ok(())
        } else {
            Err(corrupt(format!(
                "{} unexpected trailing bytes",
                self.buf.len() - self.pos
            )))
        }
    }
}

/// Wrap a payload in the framed format for the model with `guid` whose payload
/// layout is `state_version`.
pub fn frame(guid: &str, state_version: u32, payload: &[u8]) -> Vec<u8> {
    let mut w = Writer::new();
    w.buf.extend_from_slice(&MAGIC);
    w.u32(FORMAT_VERSION);
    w.u32(state_version);
    w.str(guid);
    w.u64(payload.len() as u64);
    w.buf.extend_from_slice(payload);
    let sum = fnv1a64(&w.buf);
    w.u64(sum);
    w.into_bytes()
}

/// Check the frame (magic, versions, model, length, checksum) and return the payload.
pub fn unframe<'a>(
    guid: &str,
    state_version: u32,
    bytes: &'a [u8],
) -> Result<&'a [u8], ModelError> {
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(corrupt("not a serialized FMUstate of this FMU (bad magic)"));
    }
    if bytes.len() < MAGIC.len() + 8 {
        return Err(corrupt("serialized FMUstate truncated"));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let mut sum = [0u8; 8];
    sum.copy_from_slice(tail);
    let mut r = Reader::new(&body[MAGIC.len()..]);
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(corrupt(format!(
            "serialized FMUstate format version {version}, this FMU reads {FORMAT_VERSION}"
        )));
    }
    let theirs = r.u32()?;
    if theirs != state_version {
        return Err(corrupt(format!(
            "serialized FMUstate of model state version {theirs}, this FMU reads {state_version}"
        )));
    }
    let their_guid = r.string()?;
    if their_guid != guid {
        return Err(corrupt(format!(
            "serialized FMUstate belongs to model {their_guid}, this is {guid}"
        )));
    }
    let len = r.u64()?;
    let start = r.pos;
    if len != (body.len() - MAGIC.len() - start) as u64 {
        return Err(corrupt(
            "serialized FMUstate length does not match (truncated or padded)",
        ));
    }
    if fnv1a64(body) != u64::from_le_bytes(sum) {
        return Err(corrupt(
            "serialized FMUstate checksum mismatch (corrupt bytes)",
        ));
    }
    Ok(&body[MAGIC.len() + start..])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let mut w = Writer::new();
        w.f64(1.5);
        w.f64s(&[f64::MIN_POSITIVE, -0.0, 3.0]);
        w.bool(true);
        w.str("baseline");
        w.u64(u64::MAX);
        frame("{guid}", 7, &w.into_bytes())
    }

    #[test]
    fn fnv_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let bytes = sample();
        let payload = unframe("{guid}", 7, &bytes).unwrap();
        let mut r = Reader::new(payload);
        assert_eq!(r.f64().unwrap().to_bits(), 1.5f64.to_bits());
        let mut v = [0.0; 3];
        r.f64s_into(&mut v).unwrap();
        assert_eq!(v[0], f64::MIN_POSITIVE);
        assert!(v[1].is_sign_negative());
        assert!(r.bool().unwrap());
        assert_eq!(r.string().unwrap(), "baseline");
        assert_eq!(r.u64().unwrap(), u64::MAX);
        r.finish().unwrap();
    }

    #[test]
    fn every_single_bit_flip_is_detected() {
        let bytes = sample();
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                assert!(
                    unframe("{guid}", 7, &b).is_err(),
                    "flip at {i}:{bit} accepted"
                );
            }
        }
    }

    #[test]
    fn every_truncation_and_extension_is_detected() {
        let bytes = sample();
        for n in 0..bytes.len() {
            assert!(
                unframe("{guid}", 7, &bytes[..n]).is_err(),
                "prefix {n} accepted"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(unframe("{guid}", 7, &longer).is_err());
    }

    #[test]
    fn foreign_model_and_version_are_refused() {
        let bytes = sample();
        let e = unframe("{other}", 7, &bytes).unwrap_err();
        assert!(e.to_string().contains("belongs to model"), "{e}");
        let e = unframe("{guid}", 8, &bytes).unwrap_err();
        assert!(e.to_string().contains("model state version 7"), "{e}");
        let mut w = Writer::new();
        w.buf.extend_from_slice(&MAGIC);
        w.u32(FORMAT_VERSION - 1);
        w.u64(0);
        let e = unframe("{guid}", 7, &w.into_bytes()).unwrap_err();
        assert!(e.to_string().contains("format version 2"), "{e}");
    }

    #[test]
    fn reader_refuses_short_and_malformed_payloads() {
        assert!(Reader::new(&[1, 2, 3]).u64().is_err());
        assert!(Reader::new(&[7]).bool().is_err());
        let mut w = Writer::new();
        w.f64s(&[1.0, 2.0]);
        let b = w.into_bytes();
        let mut out = [0.0; 3];
        assert!(Reader::new(&b).f64s_into(&mut out).is_err());
        let r = Reader::new(&b);
        assert!(r.finish().is_err());
        let mut huge = Writer::new();
        huge.u32(u32::MAX);
        assert!(Reader::new(&huge.into_bytes()).string().is_err());
    }
}
