//! The one place that knows how units and solutions are stored between jobs: bincode 2.0.1
//! behind a magic-and-version header, so a move to another format touches only this file.

use serde::{de::DeserializeOwned, Serialize};
use thiserror::Error;

const MAGIC: &[u8; 4] = b"BHFU";
const VERSION: u32 = 1;

/// Why stored bytes cannot be read back.
#[derive(Debug, Error)]
pub enum CodecError {
    #[error("not a bhf-stitch unit file (bad magic)")]
    BadMagic,
    #[error("unit file version {0}, this program reads version {VERSION}")]
    Version(u32),
    #[error("truncated or corrupt unit file: {0}")]
    Corrupt(String),
}

/// `value` as bytes: magic, version (u32 LE), bincode body.
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend(
        bincode::serde::encode_to_vec(value, bincode::config::standard())
            .expect("plain data encodes"),
    );
    bytes
}

/// Reads bytes written by [`encode`].
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    if bytes.len() < 8 || &bytes[..4] != MAGIC {
        return Err(CodecError::BadMagic);
    }
    let version = u32::from_le_bytes(bytes[4..8].try_into().expect("four bytes"));
    if version != VERSION {
        return Err(CodecError::Version(version));
    }
    let (value, used) = bincode::serde::decode_from_slice(&bytes[8..], bincode::config::standard())
        .map_err(|e| CodecError::Corrupt(e.to_string()))?;
    if used != bytes.len() - 8 {
        return Err(CodecError::Corrupt(format!(
            "{} trailing bytes",
            bytes.len() - 8 - used
        )));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_refusals() {
        let value = (vec![1usize, 2, 3], String::from("unit"), [0.5f64, -2.0]);
        let bytes = encode(&value);
        assert_eq!(
            decode::<(Vec<usize>, String, [f64; 2])>(&bytes).unwrap(),
            value
        );
        assert!(matches!(
            decode::<(Vec<usize>, String, [f64; 2])>(&bytes[..bytes.len() - 3]),
            Err(CodecError::Corrupt(_))
        ));
        assert!(matches!(
            decode::<u8>(b"NOPE0000"),
            Err(CodecError::BadMagic)
        ));
        let mut newer = bytes.clone();
        newer[4] = 9;
        assert!(matches!(
            decode::<(Vec<usize>, String, [f64; 2])>(&newer),
            Err(CodecError::Version(9))
        ));
    }
}
