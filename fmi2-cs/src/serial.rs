//! The byte format of a serialised FMU state.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "FMI2CSST"
//! 8       2     format version (u16, little endian), currently 1
//! 10      2     GUID length n (u16 LE)
//! 12      n     GUID of the model (UTF-8): a state of another model is refused
//! 12+n    8     payload length p (u64 LE)
//! 20+n    p     payload: postcard encoding of the snapshot (state, clock, model)
//! 20+n+p  8     checksum: first 8 bytes of SHA-256 over all preceding bytes
//! ```
//!
//! postcard writes f64 as its 8 raw bytes, so a restored state is bit-identical.

use serde::{de::DeserializeOwned, Serialize};
use sha2::{Digest, Sha256};

pub const MAGIC: &[u8; 8] = b"FMI2CSST";
pub const VERSION: u16 = 1;

#[derive(Debug, PartialEq, thiserror::Error)]
pub enum SerialError {
    #[error("serialized FMU state too short ({0} bytes)")]
    TooShort(usize),
    #[error("not a serialized FMU state of this layer (bad magic)")]
    BadMagic,
    #[error("serialized FMU state has format version {found}, this FMU reads version {expected}")]
    BadVersion { found: u16, expected: u16 },
    #[error("serialized FMU state belongs to model {found}, this FMU is {expected}")]
    ForeignGuid { found: String, expected: String },
    #[error("serialized FMU state has size {size}, its header says {expected}")]
    BadLength { size: usize, expected: u64 },
    #[error("serialized FMU state is corrupt (checksum mismatch)")]
    BadChecksum,
    #[error("serialized FMU state payload cannot be decoded: {0}")]
    Decode(String),
    #[error("FMU state cannot be encoded: {0}")]
    Encode(String),
}

fn checksum(bytes: &[u8]) -> [u8; 8] {
    let d = Sha256::digest(bytes);
    let mut c = [0u8; 8];
    c.copy_from_slice(&d[..8]);
    c
}

/// Encodes a value with its header and checksum.
pub fn encode<T: Serialize>(guid: &str, value: &T) -> Result<Vec<u8>, SerialError> {
    let payload = postcard::to_stdvec(value).map_err(|e| SerialError::Encode(e.to_string()))?;
    let g = guid.as_bytes();
    let glen = u16::try_from(g.len()).map_err(|_| SerialError::Encode("GUID too long".into()))?;
    let mut out = Vec::with_capacity(28 + g.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&glen.to_le_bytes());
    out.extend_from_slice(g);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let c = checksum(&out);
    out.extend_from_slice(&c);
    Ok(out)
}

/// Checks the header, size, GUID and checksum, then decodes the payload.
pub fn decode<T: DeserializeOwned>(guid: &str, bytes: &[u8]) -> Result<T, SerialError> {
    if bytes.len() < 12 {
        return Err(SerialError::TooShort(bytes.len()));
    }
    if &bytes[..8] != MAGIC {
        return Err(SerialError::BadMagic);
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != VERSION {
        return Err(SerialError::BadVersion { found: version, expected: VERSION });
    }
    let glen = u16::from_le_bytes([bytes[10], bytes[11]]) as usize;
    if bytes.len() < 12 + glen + 8 {
        return Err(SerialError::TooShort(bytes.len()));
    }
    let found = &bytes[12..12 + glen];
    if found != guid.as_bytes() {
        return Err(SerialError::ForeignGuid {
            found: String::from_utf8_lossy(found).into_owned(),
            expected: guid.to_string(),
        });
    }
    let mut plen = [0u8; 8];
    plen.copy_from_slice(&bytes[12 + glen..20 + glen]);
    let plen = u64::from_le_bytes(plen);
    let expected = (20 + glen as u64).saturating_add(plen).saturating_add(8);
    if bytes.len() as u64 != expected {
        return Err(SerialError::BadLength { size: bytes.len(), expected });
    }
    let body_end = bytes.len() - 8;
    if checksum(&bytes[..body_end]) != bytes[body_end..] {
        return Err(SerialError::BadChecksum);
    }
    let (value, rest) =
        postcard::take_from_bytes::<T>(&bytes[20 + glen..body_end]).map_err(|e| SerialError::Decode(e.to_string()))?;
    if !rest.is_empty() {
        return Err(SerialError::Decode(format!("{} trailing bytes in the payload", rest.len())));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_every_corruption_is_refused() {
        let v = (1.0f64 / 3.0, vec![f64::MIN_POSITIVE, -0.0], true);
        let b = encode("{g}", &v).unwrap();
        let back: (f64, Vec<f64>, bool) = decode("{g}", &b).unwrap();
        assert_eq!(back.0.to_bits(), v.0.to_bits());
        assert_eq!(back.1[1].to_bits(), (-0.0f64).to_bits());
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{h}", &b), Err(SerialError::ForeignGuid { .. })));
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{g}", &b[..b.len() - 1]), Err(SerialError::BadLength { .. })));
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{g}", &b[..5]), Err(SerialError::TooShort(5))));
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(decode::<(f64, Vec<f64>, bool)>("{g}", &c).is_err(), "flip at {i} accepted");
        }
        let mut c = b.clone();
        c[8] = 9;
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{g}", &c), Err(SerialError::BadVersion { found: 9, .. })));
    }
}
