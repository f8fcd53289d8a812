//! The one place that knows how the work files between a workflow's jobs are stored: bincode
//! 2.0.1 behind a header, so a move to another format touches only this file.
//!
//! Header (little endian): magic `BHFW`, format version (u32), kind (one byte: `P` plan,
//! `U` unit, `S` solution), the plan's id (32 bytes), payload length (u64), CRC-32 of the
//! payload (u32). A file of another kind, version or plan, a truncated or altered one, is
//! refused with the reason.

use serde::{de::DeserializeOwned, Serialize};
use thiserror::Error;

const MAGIC: &[u8; 4] = b"BHFW";
/// The work-file format this program reads and writes.
pub const FORMAT_VERSION: u32 = 9;
const HEADER: usize = 4 + 4 + 1 + 32 + 8 + 4;

/// The id of the plan a work file belongs to (a digest of the config and its inputs).
pub type PlanId = [u8; 32];

/// What a work file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Plan,
    Unit,
    Solution,
}

impl Kind {
    fn tag(self) -> u8 {
        match self {
            Self::Plan => b'P',
            Self::Unit => b'U',
            Self::Solution => b'S',
        }
    }

    fn of(tag: u8) -> Option<Self> {
        [Self::Plan, Self::Unit, Self::Solution]
            .into_iter()
            .find(|k| k.tag() == tag)
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Plan => "plan",
            Self::Unit => "unit",
            Self::Solution => "solution",
        }
    }
}

/// Why stored bytes cannot be read back.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CodecError {
    #[error("not a bhf work file (bad magic)")]
    BadMagic,
    #[error("work-file format version {0}, this program reads version {FORMAT_VERSION}")]
    Version(u32),
    #[error("a {found} file where a {expected} file was expected")]
    WrongKind {
        expected: &'static str,
        found: &'static str,
    },
    #[error("truncated: {found} bytes where the header announces {expected}")]
    Truncated { expected: u64, found: u64 },
    #[error("the checksum does not match: the file is corrupt")]
    Checksum,
    #[error("corrupt content: {0}")]
    Corrupt(String),
}

/// `value` as a work file of `kind` for the plan `plan`.
pub fn encode<T: Serialize>(kind: Kind, plan: &PlanId, value: &T) -> Vec<u8> {
    let payload = bincode::serde::encode_to_vec(value, bincode::config::standard())
        .expect("plain data encodes");
    let mut bytes = Vec::with_capacity(HEADER + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.push(kind.tag());
    bytes.extend_from_slice(plan);
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    bytes
}

/// The plan id and the value of a work file of `kind` written by [`encode`].
pub fn decode<T: DeserializeOwned>(bytes: &[u8], kind: Kind) -> Result<(PlanId, T), CodecError> {
    if bytes.len() < 8 || &bytes[..4] != MAGIC {
        return Err(CodecError::BadMagic);
    }
    let version = u32::from_le_bytes(bytes[4..8].try_into().expect("four bytes"));
    if version != FORMAT_VERSION {
        return Err(CodecError::Version(version));
    }
    if bytes.len() < HEADER {
        return Err(CodecError::Truncated {
            expected: HEADER as u64,
            found: bytes.len() as u64,
        });
    }
    match Kind::of(bytes[8]) {
        Some(found) if found == kind => {}
        found => {
            return Err(CodecError::WrongKind {
                expected: kind.name(),
                found: found.map_or("unknown", Kind::name),
            })
        }
    }
    let plan: PlanId = bytes[9..41].try_into().expect("32 bytes");
    let length = u64::from_le_bytes(bytes[41..49].try_into().expect("eight bytes"));
    let checksum = u32::from_le_bytes(bytes[49..53].try_into().expect("four bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != length {
        return Err(CodecError::Truncated {
            expected: HEADER as u64 + length,
            found: bytes.len() as u64,
        });
    }
    if crc32fast::hash(payload) != checksum {
        return Err(CodecError::Checksum);
    }
    let (value, used) = bincode::serde::decode_from_slice(payload, bincode::config::standard())
        .map_err(|e| CodecError::Corrupt(e.to_string()))?;
    if used != payload.len() {
        return Err(CodecError::Corrupt(format!(
            "{} trailing bytes",
            payload.len() - used
        )));
    }
    Ok((plan, value))
}

/// CRC-32 of a whole file's bytes, for the manifest.
pub fn checksum(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    type Value = (Vec<usize>, String, [f64; 2]);

    #[test]
    fn round_trip_and_refusals() {
        let value: Value = (vec![1, 2, 3], String::from("unit"), [0.5, -2.0]);
        let plan = [7u8; 32];
        let bytes = encode(Kind::Unit, &plan, &value);
        assert_eq!(decode::<Value>(&bytes, Kind::Unit).unwrap(), (plan, value));
        assert!(matches!(
            decode::<Value>(&bytes[..bytes.len() - 3], Kind::Unit),
            Err(CodecError::Truncated { .. })
        ));
        assert!(matches!(
            decode::<Value>(&bytes[..20], Kind::Unit),
            Err(CodecError::Truncated { .. })
        ));
        assert_eq!(
            decode::<u8>(b"NOPE0000", Kind::Unit).unwrap_err(),
            CodecError::BadMagic
        );
        let mut newer = bytes.clone();
        newer[4..8].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        assert_eq!(
            decode::<Value>(&newer, Kind::Unit).unwrap_err(),
            CodecError::Version(FORMAT_VERSION + 1)
        );
        assert_eq!(
            decode::<Value>(&bytes, Kind::Solution).unwrap_err(),
            CodecError::WrongKind {
                expected: "solution",
                found: "unit"
            }
        );
        let mut flipped = bytes.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert_eq!(
            decode::<Value>(&flipped, Kind::Unit).unwrap_err(),
            CodecError::Checksum
        );
    }
}
