//! The serialized FMU state: a versioned, little-endian byte format (not a memory dump),
//! readable by another process or another build of the same FMU version.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "TFMUSTAT"
//! 8       2     framing version (FORMAT_VERSION)
//! 10      2     model state version (CoSimModel::STATE_VERSION)
//! 12      2     GUID length g
//! 14      g     GUID (UTF-8)
//! 14+g    4     payload length p
//! 18+g    p     payload: layer fields, then the model's fields (StateWriter encoding)
//! 18+g+p  4     CRC-32 (IEEE) of bytes [0, 18+g+p)
//! ```

pub const MAGIC: &[u8; 8] = b"TFMUSTAT";
pub const FORMAT_VERSION: u16 = 1;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SerialError {
    #[error("serialized FMU state is truncated ({0} bytes)")]
    Truncated(usize),
    #[error("serialized FMU state does not start with the terrafmu magic")]
    BadMagic,
    #[error("serialized FMU state has framing version {0}, this FMU reads {FORMAT_VERSION}")]
    FormatVersion(u16),
    #[error("serialized FMU state has model state version {found}, this FMU reads {expected}")]
    StateVersion { found: u16, expected: u16 },
    #[error("serialized FMU state belongs to GUID {found}, this instance is {expected}")]
    WrongGuid { found: String, expected: String },
    #[error("serialized FMU state checksum mismatch (corrupted bytes)")]
    Checksum,
    #[error("serialized FMU state has {0} trailing bytes")]
    Trailing(usize),
    #[error("serialized FMU state holds an invalid value: {0}")]
    Invalid(String),
}

/// CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320). Bitwise: states are small and this
/// avoids a dependency for ten lines.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Appends fields in the payload encoding.
#[derive(Debug, Default)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(v as u8);
    }
    pub fn str(&mut self, v: &str) {
        self.u32(v.len() as u32);
        self.buf.extend_from_slice(v.as_bytes());
    }
    pub fn opt_f64(&mut self, v: Option<f64>) {
        self.bool(v.is_some());
        self.f64(v.unwrap_or(0.0));
    }
    /// A model's whole state as one JSON string: the payload every FMU of this crate
    /// writes (serde_json with `float_roundtrip`, so every f64 comes back bit-exact; the
    /// framing's checksum catches corrupted bytes before JSON is parsed).
    pub fn json<T: serde::Serialize>(&mut self, v: &T) {
        self.str(&serde_json::to_string(v).expect("a model state serialises to JSON"));
    }
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads fields back; every read checks the remaining length.
#[derive(Debug)]
pub struct StateReader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        StateReader { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], SerialError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|e| *e <= self.buf.len())
            .ok_or(SerialError::Truncated(self.buf.len()))?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    pub fn f64(&mut self) -> Result<f64, SerialError> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn i32(&mut self) -> Result<i32, SerialError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn u16(&mut self) -> Result<u16, SerialError> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap()))
    }
    pub fn u32(&mut self) -> Result<u32, SerialError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn bool(&mut self) -> Result<bool, SerialError> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(SerialError::Invalid(format!("boolean byte {b}"))),
        }
    }
    pub fn str(&mut self) -> Result<String, SerialError> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| SerialError::Invalid("string is not UTF-8".into()))
    }
    pub fn opt_f64(&mut self) -> Result<Option<f64>, SerialError> {
        let some = self.bool()?;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    /// The counterpart of [`StateWriter::json`].
    pub fn json<T: serde::de::DeserializeOwned>(&mut self) -> Result<T, SerialError> {
        serde_json::from_str(&self.str()?).map_err(|e| SerialError::Invalid(e.to_string()))
    }
    pub fn finish(&self) -> Result<(), SerialError> {
        match self.buf.len() - self.pos {
            0 => Ok(()),
            n => Err(SerialError::Trailing(n)),
        }
    }
}

/// Wrap a payload in the framing.
pub fn frame(guid: &str, state_version: u16, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 22);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&state_version.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u16).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Check the framing and return the payload.
pub fn unframe<'a>(
    bytes: &'a [u8],
    guid: &str,
    state_version: u16,
) -> Result<&'a [u8], SerialError> {
    let truncated = || SerialError::Truncated(bytes.len());
    if bytes.len() < 14 {
        return Err(if bytes.len() >= 8 && &bytes[..8] != MAGIC {
            SerialError::BadMagic
        } else {
            truncated()
        });
    }
    if &bytes[..8] != MAGIC {
        return Err(SerialError::BadMagic);
    }
    let g = u16::from_le_bytes([bytes[12], bytes[13]]) as usize;
    let p_at = 14 + g;
    let p = bytes
        .get(p_at..p_at + 4)
        .map(|b| u32::from_le_bytes(b.try_into().unwrap()) as usize)
        .ok_or_else(truncated)?;
    let end = p_at + 4 + p;
    let crc = bytes
        .get(end..end + 4)
        .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
        .ok_or_else(truncated)?;
    if bytes.len() > end + 4 {
        return Err(SerialError::Trailing(bytes.len() - end - 4));
    }
    // The checksum first: a flipped bit anywhere must read as corruption, not as a
    // misleading version or GUID complaint.
    if crc32(&bytes[..end]) != crc {
        return Err(SerialError::Checksum);
    }
    let format = u16::from_le_bytes([bytes[8], bytes[9]]);
    if format != FORMAT_VERSION {
        return Err(SerialError::FormatVersion(format));
    }
    let found_version = u16::from_le_bytes([bytes[10], bytes[11]]);
    if found_version != state_version {
        return Err(SerialError::StateVersion {
            found: found_version,
            expected: state_version,
        });
    }
    let found_guid = String::from_utf8_lossy(&bytes[14..p_at]);
    if found_guid != guid {
        return Err(SerialError::WrongGuid {
            found: found_guid.into_owned(),
            expected: guid.to_string(),
        });
    }
    Ok(&bytes[p_at + 4..end])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_check_value() {
        // The standard check value of CRC-32/IEEE.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    const G: &str = "{guid}";

    fn sample() -> Vec<u8> {
        let mut w = StateWriter::new();
        w.f64(1.5);
        w.i32(-7);
        w.bool(true);
        w.str("dry sand");
        w.opt_f64(None);
        frame("{guid}", 3, &w.into_bytes())
    }

    #[test]
    fn round_trip() {
        let bytes = sample();
        let payload = unframe(&bytes, "{guid}", 3).unwrap();
        let mut r = StateReader::new(payload);
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.i32().unwrap(), -7);
        assert!(r.bool().unwrap());
        assert_eq!(r.str().unwrap(), "dry sand");
        assert_eq!(r.opt_f64().unwrap(), None);
        r.finish().unwrap();
    }

    #[test]
    fn every_truncation_is_rejected() {
        let bytes = sample();
        for n in 0..bytes.len() {
            let e = unframe(&bytes[..n], "{guid}", 3).unwrap_err();
            assert!(
                matches!(e, SerialError::Truncated(_) | SerialError::Checksum),
                "len {n}: {e}"
            );
        }
    }

    #[test]
    fn every_single_bit_flip_is_rejected() {
        let bytes = sample();
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                assert!(unframe(&b, "{guid}", 3).is_err(), "byte {i} bit {bit}");
            }
        }
    }

    #[test]
    fn foreign_states_are_rejected_by_name() {
        let bytes = sample();
        assert!(matches!(
            unframe(&bytes, "{other}", 3),
            Err(SerialError::WrongGuid { .. })
        ));
        assert!(matches!(
            unframe(&bytes, "{guid}", 4),
            Err(SerialError::StateVersion {
                found: 3,
                expected: 4
            })
        ));
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(matches!(
            unframe(&longer, "{guid}", 3),
            Err(SerialError::Trailing(1))
        ));
        assert_eq!(
            unframe(b"NOTMAGIC and more bytes", "{guid}", 3),
            Err(SerialError::BadMagic)
        );
    }

    #[test]
    fn reader_rejects_short_payloads_and_bad_booleans() {
        assert!(StateReader::new(&[1, 2, 3]).f64().is_err());
        assert!(StateReader::new(&[2]).bool().is_err());
        assert!(StateReader::new(&[9, 0, 0, 0, b'a']).str().is_err());
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_bytes_are_rejected_without_panicking(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..200)) {
            proptest::prop_assert!(unframe(&bytes, G, 3).is_err() || bytes == sample());
        }

        #[test]
        fn any_truncation_or_extension_of_a_valid_state_is_rejected(cut in 0usize..60, extra in proptest::collection::vec(proptest::num::u8::ANY, 1..8)) {
            let bytes = sample();
            let n = cut.min(bytes.len() - 1);
            proptest::prop_assert!(unframe(&bytes[..n], G, 3).is_err());
            let mut longer = bytes.clone();
            longer.extend_from_slice(&extra);
            proptest::prop_assert!(unframe(&longer, G, 3).is_err());
        }
    }
}
