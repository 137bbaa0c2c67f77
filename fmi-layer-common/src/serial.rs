//! The byte format of a serialised FMU state.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "FMI2CSST"
//! 8       2     format version (u16, little endian), currently 2
//! 10      8     layout hash (u64 LE) of the payload's Rust type in the writing build: a
//!               state of another build of the same GUID is refused rather than misread
//! 18      2     GUID length n (u16 LE)
//! 20      n     GUID of the model (UTF-8): a state of another model is refused
//! 20+n    8     payload length p (u64 LE)
//! 28+n    p     payload: postcard encoding of the snapshot (state, clock, model)
//! 28+n+p  8     checksum: first 8 bytes of SHA-256 over all preceding bytes
//! ```
//!
//! postcard writes f64 as its 8 raw bytes, so a restored state is bit-identical. The
//! checksum only catches accidents (anyone can recompute it); what makes a decoded state
//! safe to use is the value checks the caller runs on it (see [`all_finite`] and the
//! layer's restore checks). Free of FMI-version types.

use serde::{de::DeserializeOwned, Serialize};
use sha2::{Digest, Sha256};

/// The first 8 bytes of every serialised state (ASCII "FMI2CSST"; the same for the FMI 3.0
/// layer, whose states differ in GUID and layout hash): anything else is refused as not a
/// state of this layer.
pub const MAGIC: &[u8; 8] = b"FMI2CSST";
/// The format version this build writes and the only one it reads; raise it when the header
/// layout changes (the payload's layout is covered by the layout hash instead).
pub const VERSION: u16 = 2;

/// Bytes before the GUID.
const HEAD: usize = 20;

/// Why a byte string is not a state this build can restore (or a value could not be encoded).
/// The messages go to the importer's log as they are.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum SerialError {
    /// Too short for the 20-byte header, or for the GUID and payload length the header
    /// announces (the size is given).
    #[error("serialized FMU state too short ({0} bytes)")]
    TooShort(usize),
    /// The first 8 bytes are not [`MAGIC`]: not a serialised state of this layer.
    #[error("not a serialized FMU state of this layer (bad magic)")]
    BadMagic,
    /// Written in another format version.
    #[error("serialized FMU state has format version {found}, this FMU reads version {expected}")]
    BadVersion {
        /// The version in the header.
        found: u16,
        /// [`VERSION`].
        expected: u16,
    },
    /// Written by another build of this model (same GUID, different Rust layout of the
    /// payload), which this build could misread.
    #[error(
        "serialized FMU state has layout {found:016x}, this build reads \
        layout {expected:016x} (a state of another build of this FMU)"
    )]
    BadLayout {
        /// The layout hash in the header.
        found: u64,
        /// This build's layout hash.
        expected: u64,
    },
    /// A state of another model (or another version of its interface).
    #[error("serialized FMU state belongs to model {found}, this FMU is {expected}")]
    ForeignGuid {
        /// The GUID in the header (lossily decoded as UTF-8).
        found: String,
        /// This model's GUID.
        expected: String,
    },
    /// Truncated or with trailing bytes: the total size is not what the header's lengths give.
    #[error("serialized FMU state has size {size}, its header says {expected}")]
    BadLength {
        /// The number of bytes given.
        size: usize,
        /// The number the header's GUID and payload lengths add up to.
        expected: u64,
    },
    /// The checksum does not match the bytes before it: the state was altered or damaged.
    #[error("serialized FMU state is corrupt (checksum mismatch)")]
    BadChecksum,
    /// The payload does not decode as this model's snapshot, or leaves bytes over (postcard's
    /// message, or the count of trailing bytes).
    #[error("serialized FMU state payload cannot be decoded: {0}")]
    Decode(String),
    /// Encoding failed (a GUID longer than 65535 bytes, or a serde error of the model's value).
    #[error("FMU state cannot be encoded: {0}")]
    Encode(String),
}

/// The checksum field of a state: first 8 bytes of SHA-256 over the bytes before it.
pub fn checksum(bytes: &[u8]) -> [u8; 8] {
    let d = Sha256::digest(bytes);
    let mut c = [0u8; 8];
    c.copy_from_slice(&d[..8]);
    c
}

/// Encodes a value with its header and checksum.
pub fn encode<T: Serialize>(guid: &str, layout: u64, value: &T) -> Result<Vec<u8>, SerialError> {
    let payload = postcard::to_stdvec(value).map_err(|e| SerialError::Encode(e.to_string()))?;
    let g = guid.as_bytes();
    let glen = u16::try_from(g.len()).map_err(|_| SerialError::Encode("GUID too long".into()))?;
    let mut out = Vec::with_capacity(HEAD + 16 + g.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&layout.to_le_bytes());
    out.extend_from_slice(&glen.to_le_bytes());
    out.extend_from_slice(g);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let c = checksum(&out);
    out.extend_from_slice(&c);
    Ok(out)
}

/// Checks the header, size, GUID and checksum, then decodes the payload.
pub fn decode<T: DeserializeOwned>(guid: &str, layout: u64, bytes: &[u8]) -> Result<T, SerialError> {
    if bytes.len() < HEAD {
        return Err(SerialError::TooShort(bytes.len()));
    }
    if &bytes[..8] != MAGIC {
        return Err(SerialError::BadMagic);
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != VERSION {
        return Err(SerialError::BadVersion { found: version, expected: VERSION });
    }
    let mut found_layout = [0u8; 8];
    found_layout.copy_from_slice(&bytes[10..18]);
    let found_layout = u64::from_le_bytes(found_layout);
    let glen = u16::from_le_bytes([bytes[18], bytes[19]]) as usize;
    if bytes.len() < HEAD + glen + 8 {
        return Err(SerialError::TooShort(bytes.len()));
    }
    let found = &bytes[HEAD..HEAD + glen];
    if found != guid.as_bytes() {
        return Err(SerialError::ForeignGuid {
            found: String::from_utf8_lossy(found).into_owned(),
            expected: guid.to_string(),
        });
    }
    // After the GUID, so a state of another model is named as such.
    if found_layout != layout {
        return Err(SerialError::BadLayout { found: found_layout, expected: layout });
    }
    let mut plen = [0u8; 8];
    plen.copy_from_slice(&bytes[HEAD + glen..HEAD + 8 + glen]);
    let plen = u64::from_le_bytes(plen);
    let expected = ((HEAD + 8 + glen) as u64).saturating_add(plen).saturating_add(8);
    if bytes.len() as u64 != expected {
        return Err(SerialError::BadLength { size: bytes.len(), expected });
    }
    let body_end = bytes.len() - 8;
    if checksum(&bytes[..body_end]) != bytes[body_end..] {
        return Err(SerialError::BadChecksum);
    }
    let (value, rest) = postcard::take_from_bytes::<T>(&bytes[HEAD + 8 + glen..body_end])
        .map_err(|e| SerialError::Decode(e.to_string()))?;
    if !rest.is_empty() {
        return Err(SerialError::Decode(format!("{} trailing bytes in the payload", rest.len())));
    }
    Ok(value)
}

/// Whether every `f32`/`f64` in a value is finite: the value is walked with serde, so a
/// decoded state is checked field by field without the checker knowing its type.
pub fn all_finite<T: Serialize + ?Sized>(value: &T) -> bool {
    value.serialize(FiniteCheck).is_ok()
}

/// A serde serializer that writes nothing and fails at the first non-finite float.
struct FiniteCheck;

#[derive(Debug)]
struct NotFinite;

impl std::fmt::Display for NotFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a value is not finite")
    }
}

impl std::error::Error for NotFinite {}

impl serde::ser::Error for NotFinite {
    fn custom<M: std::fmt::Display>(_: M) -> Self {
        NotFinite
    }
}

type Check = Result<(), NotFinite>;

macro_rules! accept {
    ($($f:ident: $t:ty),*) => { $(fn $f(self, _: $t) -> Check { Ok(()) })* };
}

impl serde::Serializer for FiniteCheck {
    type Ok = ();
    type Error = NotFinite;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    accept!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
            serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64, serialize_char: char,
            serialize_str: &str, serialize_bytes: &[u8], serialize_unit_struct: &'static str);

    fn serialize_f32(self, v: f32) -> Check {
        if v.is_finite() {
            Ok(())
        } else {
            Err(NotFinite)
        }
    }
    fn serialize_f64(self, v: f64) -> Check {
        if v.is_finite() {
            Ok(())
        } else {
            Err(NotFinite)
        }
    }
    fn serialize_none(self) -> Check {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Check {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Check {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Check {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Check {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        v: &T,
    ) -> Check {
        v.serialize(self)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_tuple_variant(self, _: &'static str, _: u32, _: &'static str, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_struct_variant(self, _: &'static str, _: u32, _: &'static str, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
}

macro_rules! compound {
    ($tr:ident, $f:ident $(, $key:ty)?) => {
        impl serde::ser::$tr for FiniteCheck {
            type Ok = ();
            type Error = NotFinite;
            fn $f<T: Serialize + ?Sized>(&mut self, $(_: $key,)? v: &T) -> Check {
                v.serialize(FiniteCheck)
            }
            fn end(self) -> Check {
                Ok(())
            }
        }
    };
}
compound!(SerializeSeq, serialize_element);
compound!(SerializeTuple, serialize_element);
compound!(SerializeTupleStruct, serialize_field);
compound!(SerializeTupleVariant, serialize_field);
compound!(SerializeStruct, serialize_field, &'static str);
compound!(SerializeStructVariant, serialize_field, &'static str);

impl serde::ser::SerializeMap for FiniteCheck {
    type Ok = ();
    type Error = NotFinite;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Check {
        k.serialize(FiniteCheck)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Check {
        v.serialize(FiniteCheck)
    }
    fn end(self) -> Check {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_every_corruption_is_refused() {
        let v = (1.0f64 / 3.0, vec![f64::MIN_POSITIVE, -0.0], true);
        let b = encode("{g}", 7, &v).unwrap();
        let back: (f64, Vec<f64>, bool) = decode("{g}", 7, &b).unwrap();
        assert_eq!(back.0.to_bits(), v.0.to_bits());
        assert_eq!(back.1[1].to_bits(), (-0.0f64).to_bits());
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{h}", 7, &b), Err(SerialError::ForeignGuid { .. })));
        assert!(matches!(
            decode::<(f64, Vec<f64>, bool)>("{g}", 7, &b[..b.len() - 1]),
            Err(SerialError::BadLength { .. })
        ));
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{g}", 7, &b[..5]), Err(SerialError::TooShort(5))));
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(decode::<(f64, Vec<f64>, bool)>("{g}", 7, &c).is_err(), "flip at {i} accepted");
        }
        let mut c = b.clone();
        c[8] = 9;
        assert!(matches!(decode::<(f64, Vec<f64>, bool)>("{g}", 7, &c), Err(SerialError::BadVersion { found: 9, .. })));
        assert!(matches!(
            decode::<(f64, Vec<f64>, bool)>("{g}", 8, &b),
            Err(SerialError::BadLayout { found: 7, expected: 8 })
        ));
    }

    #[test]
    fn a_state_cut_anywhere_is_refused_without_a_panic() {
        // Cut inside the header, the GUID, the payload-length field, the payload and the
        // checksum: every prefix is an error value, and decoding never panics (a panic would
        // only surface as fmi2Fatal through the layer's guard).
        let b = encode("{guid}", 3, &(0.25f64, vec![1u32, 2, 3], String::from("x"))).unwrap();
        for n in 0..b.len() {
            let cut = &b[..n];
            let r = std::panic::catch_unwind(|| decode::<(f64, Vec<u32>, String)>("{guid}", 3, cut));
            assert!(matches!(r, Ok(Err(_))), "a state cut to {n} of {} bytes: {r:?}", b.len());
        }
    }

    #[test]
    fn all_finite_finds_a_nan_anywhere() {
        #[derive(Serialize)]
        struct Inner {
            x: [f64; 2],
            y: Option<f64>,
        }
        #[derive(Serialize)]
        struct Outer {
            n: u64,
            inner: Vec<Inner>,
        }
        let ok =
            Outer { n: 3, inner: vec![Inner { x: [1.0, -0.0], y: None }, Inner { x: [f64::MAX, 2.0], y: Some(1.0) }] };
        assert!(all_finite(&ok));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let v =
                Outer { n: 3, inner: vec![Inner { x: [1.0, 2.0], y: None }, Inner { x: [1.0, 2.0], y: Some(bad) }] };
            assert!(!all_finite(&v));
            let v = Outer { n: 3, inner: vec![Inner { x: [1.0, bad], y: None }] };
            assert!(!all_finite(&v));
        }
    }
}
