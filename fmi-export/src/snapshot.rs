//! Saved states as bytes: a versioned, GUID-bound, checksummed envelope around the JSON of
//! whatever the front end saves (its own bookkeeping and the model).
//!
//! Byte format, version 1 (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `FMI2SNAP` |
//! | 4 | format version (1) |
//! | 2 + n | GUID length and GUID of the model (UTF-8) |
//! | 8 + m | payload length and payload: JSON (serde_json, float_roundtrip) |
//! | 8 | the first 8 bytes of SHA-256 over everything before |
//!
//! Deserializing checks each field and returns a message naming the first one that is wrong;
//! what the payload means is checked by the caller (the front end's state, then
//! [`crate::Model::check_restored`]).

use serde::de::DeserializeOwned;
use serde::Serialize;
use sha2::{Digest, Sha256};

const MAGIC: &[u8; 8] = b"FMI2SNAP";
const FORMAT_VERSION: u32 = 1;

fn checksum(bytes: &[u8]) -> [u8; 8] {
    Sha256::digest(bytes)[..8]
        .try_into()
        .expect("SHA-256 has 32 bytes")
}

/// Serializes an FMU state.
pub fn serialize<T: Serialize>(guid: &str, state: &T) -> Result<Vec<u8>, String> {
    let payload = serde_json::to_vec(state)
        .map_err(|e| format!("the FMU state cannot be serialized: {e}"))?;
    let guid_len = u16::try_from(guid.len()).map_err(|_| "GUID too long".to_string())?;
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 30);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&guid_len.to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let sum = checksum(&out);
    out.extend_from_slice(&sum);
    Ok(out)
}

/// Reads `n` bytes at `*pos`, naming `what` if the buffer is too short.
fn take<'a>(bytes: &'a [u8], pos: &mut usize, n: usize, what: &str) -> Result<&'a [u8], String> {
    let end = pos
        .checked_add(n)
        .filter(|&end| end <= bytes.len())
        .ok_or_else(|| {
            format!(
                "serialized FMU state is truncated: {what} needs {n} bytes at offset {}, but only {} bytes are given",
                *pos,
                bytes.len()
            )
        })?;
    let slice = &bytes[*pos..end];
    *pos = end;
    Ok(slice)
}

/// Reads the `N` bytes of a fixed-size field at `*pos` (see [`take`]).
fn field<const N: usize>(bytes: &[u8], pos: &mut usize, what: &str) -> Result<[u8; N], String> {
    let slice = take(bytes, pos, N, what)?;
    Ok(slice.try_into().expect("take returns N bytes"))
}

/// Deserializes an FMU state written by [`serialize`] for the model with `guid`.
pub fn deserialize<T: DeserializeOwned>(guid: &str, bytes: &[u8]) -> Result<T, String> {
    let mut pos = 0;
    if field(bytes, &mut pos, "the magic number")? != *MAGIC {
        return Err("serialized FMU state does not start with the magic number FMI2SNAP".into());
    }
    let version = u32::from_le_bytes(field(bytes, &mut pos, "the format version")?);
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}, this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let guid_len = u16::from_le_bytes(field(bytes, &mut pos, "the GUID length")?) as usize;
    let stored_guid = take(bytes, &mut pos, guid_len, "the GUID")?;
    if stored_guid != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to GUID {}, not to this FMU ({guid})",
            String::from_utf8_lossy(stored_guid)
        ));
    }
    let payload_len = u64::from_le_bytes(field(bytes, &mut pos, "the payload length")?);
    let payload_len = usize::try_from(payload_len)
        .map_err(|_| format!("serialized FMU state payload length {payload_len} is too large"))?;
    let payload = take(bytes, &mut pos, payload_len, "the payload")?;
    let body_end = pos;
    let stored_sum: [u8; 8] = field(bytes, &mut pos, "the checksum")?;
    if pos != bytes.len() {
        return Err(format!(
            "serialized FMU state has {} trailing bytes after the checksum",
            bytes.len() - pos
        ));
    }
    if stored_sum != checksum(&bytes[..body_end]) {
        return Err("serialized FMU state fails its checksum (corrupted bytes)".into());
    }
    serde_json::from_slice(payload)
        .map_err(|e| format!("serialized FMU state payload is not a valid state: {e}"))
}
