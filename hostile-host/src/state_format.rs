//! The envelope of the FMUs' serialized FMU state (format version 1 of the export layer: magic
//! `FMI2SNAP`, version, GUID, payload length, payload, first 8 bytes of SHA-256 over all
//! before), written here independently so that a fuzzer can hand the FMU any payload with a
//! valid envelope and reach the payload's own checks.

use sha2::{Digest, Sha256};

pub const MAGIC: &[u8; 8] = b"FMI2SNAP";
pub const FORMAT_VERSION: u32 = 1;

/// `payload` wrapped for the FMU with `guid`.
pub fn envelope(guid: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 30);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u16).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let digest = Sha256::digest(&out);
    out.extend_from_slice(&digest[..8]);
    out
}

/// The payload of serialized state `bytes`, if its envelope is well formed (checksum not
/// checked): used to turn real states into seeds of the wrapped-payload fuzz input.
pub fn payload(bytes: &[u8]) -> Option<&[u8]> {
    if bytes.len() < 14 || &bytes[..8] != MAGIC {
        return None;
    }
    let guid_len = u16::from_le_bytes([bytes[12], bytes[13]]) as usize;
    let at = 14 + guid_len;
    let len = u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?) as usize;
    bytes.get(at + 8..at + 8 + len)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_and_payload_round_trip() {
        let bytes = envelope("{guid}", b"{\"x\":1}");
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(bytes.len(), 8 + 4 + 2 + 6 + 8 + 7 + 8);
        assert_eq!(payload(&bytes), Some(&b"{\"x\":1}"[..]));
        assert_eq!(payload(&bytes[..20]), None);
    }
}
