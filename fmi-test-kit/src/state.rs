//! Serialized FMU states as hostile input ([`run_fmu_state`]).
//!
//! The FMUs' state envelope (format version 1: magic `FMI2SNAP`, version, GUID or
//! instantiationToken, payload length, JSON payload, the first 8 bytes of SHA-256 over all
//! before) is written here independently: its checksum detects corruption, not forgery, so a
//! host that recomputes it hands the FMU any payload. The input's first byte picks how the
//! bytes offered to fmi2DeSerializeFMUstate / fmi3DeserializeFMUState are made ([`mode`]):
//! raw; a payload wrapped in a valid envelope; or a real state of the FMU (a template, made by
//! one of the seed sessions) with its payload edited byte by byte, or mutated as JSON (numbers
//! to 0, null, huge, tiny or negative; arrays shortened, lengthened or emptied; fields dropped),
//! then re-signed with the template's own header. An accepted state is set on an initialized
//! instance, stepped, read, serialized and read back again; a template re-signed unchanged must
//! be accepted.

use serde_json::Value as Json;
use sha2::{Digest, Sha256};

use crate::reader::Reader;
use crate::seeds::state_sessions;
use crate::session::{serialized_state_after, Session};
use crate::{Fmi, Fmu, Host, LogRecord, Status, OK};

pub const MAGIC: &[u8; 8] = b"FMI2SNAP";
pub const FORMAT_VERSION: u32 = 1;

/// The first byte of a [`run_fmu_state`] input, modulo 4.
pub mod mode {
    /// The rest of the input, as it is.
    pub const RAW: u8 = 0;
    /// The rest of the input as the payload of a valid envelope.
    pub const WRAPPED: u8 = 1;
    /// Template (next byte), then edits of its payload: (kind, position as u16, byte)...
    pub const BYTE_EDITS: u8 = 2;
    /// Template (next byte), then JSON mutations: (node as u16, kind)...
    pub const JSON: u8 = 3;
}

/// Header (magic, version, key length and key) and payload of serialized state `bytes`, if its
/// layout is well formed (magic and checksum not checked).
pub fn split(bytes: &[u8]) -> Option<(&[u8], &[u8])> {
    let key_len = u16::from_le_bytes(bytes.get(12..14)?.try_into().ok()?) as usize;
    let at = 14 + key_len;
    let len = u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?);
    let start = at + 8;
    let payload = bytes.get(start..start.checked_add(usize::try_from(len).ok()?)?)?;
    Some((&bytes[..at], payload))
}

/// `header`, the payload length, `payload`, and the checksum over all of them.
pub fn sign(header: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = [header, &(payload.len() as u64).to_le_bytes(), payload].concat();
    let digest = Sha256::digest(&out);
    out.extend_from_slice(&digest[..8]);
    out
}

/// `payload` in a valid envelope for the FMU with GUID / instantiationToken `key`.
pub fn envelope(key: &str, payload: &[u8]) -> Vec<u8> {
    let version = FORMAT_VERSION.to_le_bytes();
    let key_len = (key.len() as u16).to_le_bytes();
    let header = [&MAGIC[..], &version, &key_len, key.as_bytes()].concat();
    sign(&header, payload)
}

/// `bytes` (a serialized state, perhaps edited) with its checksum made right again.
pub fn resigned(bytes: &[u8]) -> Option<Vec<u8>> {
    let (header, payload) = split(bytes)?;
    Some(sign(header, payload))
}

impl<V: Fmi> Fmu<V> {
    /// Real serialized states of this FMU: the last state of each of the seed sessions that
    /// gives one (built on first use).
    pub fn templates(&self) -> &[Vec<u8>] {
        self.templates.get_or_init(|| {
            let templates: Vec<Vec<u8>> = state_sessions(self)
                .iter()
                .map(|(_, sequence)| serialized_state_after(self, sequence))
                .filter(|bytes| split(bytes).is_some())
                .collect();
            assert!(
                !templates.is_empty(),
                "{}: no seed session gives a state",
                self.name
            );
            templates
        })
    }
}

/// Applies edits read from `r` to `payload`: overwrite, insert, remove a byte, or cut there.
fn edit_bytes(payload: &mut Vec<u8>, r: &mut Reader) {
    while !r.is_empty() {
        let kind = r.byte();
        let at = r.u16() as usize % (payload.len() + 1);
        let value = r.byte();
        match kind % 4 {
            0 if at < payload.len() => payload[at] = value,
            1 => payload.insert(at, value),
            2 if at < payload.len() => {
                payload.remove(at);
            }
            3 => payload.truncate(at),
            _ => {}
        }
    }
}

/// The JSON pointers of every node of `v` (itself first), depth first.
fn pointers(v: &Json, path: &str, out: &mut Vec<String>) {
    out.push(path.to_string());
    match v {
        Json::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                pointers(item, &format!("{path}/{i}"), out);
            }
        }
        Json::Object(fields) => {
            for (key, item) in fields {
                let key = key.replace('~', "~0").replace('/', "~1");
                pointers(item, &format!("{path}/{key}"), out);
            }
        }
        _ => {}
    }
}

/// Removes the node at `pointer` from its parent (a field dropped, an element removed).
fn remove(root: &mut Json, pointer: &str) {
    let Some((parent, key)) = pointer.rsplit_once('/') else {
        return;
    };
    match root.pointer_mut(parent) {
        Some(Json::Object(fields)) => {
            fields.remove(&key.replace("~1", "/").replace("~0", "~"));
        }
        Some(Json::Array(items)) => {
            if let Some(i) = key.parse::<usize>().ok().filter(|&i| i < items.len()) {
                items.remove(i);
            }
        }
        _ => {}
    }
}

/// Applies up to 16 mutations read from `r` to `root`: (node as u16, kind).
fn mutate_json(root: &mut Json, r: &mut Reader) {
    for _ in 0..16 {
        if r.is_empty() {
            return;
        }
        let mut all = Vec::new();
        pointers(root, "", &mut all);
        let pointer = &all[r.u16() as usize % all.len()];
        let kind = r.byte() % 16;
        if kind == 15 {
            remove(root, pointer);
            continue;
        }
        let Some(node) = root.pointer_mut(pointer) else {
            continue;
        };
        let number = node.as_f64();
        *node = match (kind, &mut *node) {
            (0, _) => Json::from(0),
            (1, Json::Bool(b)) => Json::Bool(!*b),
            (1, Json::Array(items)) => {
                items.pop();
                continue;
            }
            (1, _) => number.map_or(Json::from(""), |x| Json::from(-x)),
            (2, _) => Json::from(1e308),
            (3, _) => Json::from(-1e308),
            (4, _) => Json::from(5e-324),
            // What serde_json writes for NaN and the infinities.
            (5, _) => Json::Null,
            (6, _) => Json::from(u64::MAX),
            (7, _) => Json::from(-1),
            (8, _) => Json::from(number.map_or(1e6, |x| x * 1e6)),
            (9, _) => Json::from(number.map_or(1e-6, |x| x / 1e6)),
            (10, _) => Json::from(i64::MIN),
            (11, Json::Array(items)) => {
                let last = items.last().cloned().unwrap_or(Json::from(0));
                items.push(last);
                continue;
            }
            (11, _) => Json::from(number.map_or(1.0, |x| x + 1.0)),
            (12, Json::Array(items)) => {
                items.truncate(items.len() / 2);
                continue;
            }
            (13, Json::Array(items)) if items.len() <= 4096 => {
                items.extend_from_within(..);
                continue;
            }
            (14, _) => Json::from("NaN"),
            _ => continue,
        };
    }
}

/// The bytes `r` describes (see [`mode`]), and whether they are a template re-signed unchanged.
fn state_bytes<V: Fmi>(fmu: &Fmu<V>, r: &mut Reader) -> (Vec<u8>, bool) {
    let mode = r.byte() % 4;
    if mode == mode::RAW {
        return (r.rest().to_vec(), false);
    }
    if mode == mode::WRAPPED {
        return (envelope(&fmu.token, r.rest()), false);
    }
    let templates = fmu.templates();
    let template = &templates[r.byte() as usize % templates.len()];
    let (header, payload) = split(template).expect("templates have a layout");
    let unchanged = r.is_empty();
    let payload = if mode == mode::BYTE_EDITS {
        let mut payload = payload.to_vec();
        edit_bytes(&mut payload, r);
        payload
    } else {
        let mut json: Json = serde_json::from_slice(payload)
            .unwrap_or_else(|e| panic!("{}: a real state's payload is not JSON: {e}", fmu.name));
        mutate_json(&mut json, r);
        serde_json::to_vec(&json).expect("JSON values serialize")
    };
    (sign(header, &payload), unchanged)
}

/// Offers `bytes` to a fresh initialized instance of `fmu` (with a logger) and returns the
/// status of the deserialization and what it logged; an accepted state is freed.
pub fn offer_state<V: Fmi>(fmu: &Fmu<V>, bytes: &[u8]) -> (Status, Vec<LogRecord>) {
    let host = Host::new(fmu);
    host.init(0.0);
    host.log.take();
    let mut s = std::ptr::null_mut();
    let status = (V::DESERIALIZE)(&fmu.functions, host.c, bytes, &mut s);
    let records = host.log.take();
    if !s.is_null() {
        (V::FREE_STATE)(&fmu.functions, host.c, &mut s);
    }
    (status, records)
}

/// Offers the state `data` describes (module docs) to an initialized instance of `fmu`; an
/// accepted state is set, stepped three times (outputs read, never NaN), and serialized and
/// read back again. Panics when the FMU breaks a guarantee.
pub fn run_fmu_state<V: Fmi>(fmu: &Fmu<V>, data: &[u8]) {
    let mut r = Reader::new(data);
    let (bytes, unchanged) = state_bytes(fmu, &mut r);
    let name = &fmu.name;
    let mut session = Session::new(fmu);
    session.start();
    let mut s = std::ptr::null_mut();
    let status = session.deserialize(&bytes, &mut s);
    assert!(
        status == OK || !unchanged,
        "{name}: a real state, re-signed unchanged, is refused"
    );
    if status == OK {
        session.states[0] = s;
        if session.call("SetFMUState", |f, c| (V::SET_STATE)(f, c, s)) == OK {
            session.after_state_set();
            for _ in 0..3 {
                let t = session.now();
                if session.step(t, 1e-4, false, 0) != OK {
                    break;
                }
                for vr in fmu.real_outputs() {
                    let mut v = [f64::NAN];
                    if session.call("GetReal", |f, c| (V::GET_REAL)(f, c, &[vr], &mut v, 1)) == OK {
                        assert!(
                            !v[0].is_nan(),
                            "{name}: output vr {vr} is NaN after a step from a deserialized state"
                        );
                    }
                }
            }
        }
        // An accepted state must serialize, and its bytes must be accepted again.
        let mut size = 0;
        let sized = session.call("SerializedFMUStateSize", |f, c| {
            (V::STATE_SIZE)(f, c, s, &mut size)
        });
        assert_eq!(sized, OK, "{name}: an accepted state does not serialize");
        let mut again = vec![0u8; size];
        session.call_ok("SerializeFMUState", |f, c| {
            (V::SERIALIZE)(f, c, s, &mut again, size)
        });
        let mut s2 = std::ptr::null_mut();
        let read = session.deserialize(&again, &mut s2);
        let refused = "the bytes of an accepted state are refused when read back";
        assert_eq!(read, OK, "{name}: {refused}");
        session.states[1] = s2;
    }
    session.finish();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_split_and_resign_agree() {
        let bytes = envelope("{guid}", b"{\"x\":1}");
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(bytes.len(), 8 + 4 + 2 + 6 + 8 + 7 + 8);
        let (header, payload) = split(&bytes).unwrap();
        assert_eq!((header.len(), payload), (20, &b"{\"x\":1}"[..]));
        assert_eq!(split(&bytes[..20]), None);
        assert_eq!(resigned(&bytes).unwrap(), bytes);
        let mut edited = bytes.clone();
        edited[33] = b'2';
        let fixed = resigned(&edited).unwrap();
        assert_ne!(fixed[fixed.len() - 8..], edited[edited.len() - 8..]);
        assert_eq!(fixed, envelope("{guid}", b"{\"x\":2}"));
    }

    #[test]
    fn json_mutations_reach_every_kind_of_node() {
        let json = || serde_json::json!({"a": [1.5, 2.5, 3.5], "b": {"c": true}, "d/e": 7});
        let mutated = |program: &[u8]| {
            let mut v = json();
            mutate_json(&mut v, &mut Reader::new(program));
            v
        };
        // Node order: "", /a, /a/0, /a/1, /a/2, /b, /b/c, /d~1e.
        assert_eq!(mutated(&[2, 0, 0])["a"][0], 0);
        assert_eq!(mutated(&[1, 0, 1])["a"].as_array().unwrap().len(), 2);
        assert_eq!(mutated(&[1, 0, 13])["a"].as_array().unwrap().len(), 6);
        assert_eq!(mutated(&[6, 0, 1])["b"]["c"], false);
        assert!(mutated(&[7, 0, 15]).get("d/e").is_none());
        assert!(mutated(&[5, 0, 15]).get("b").is_none());
        assert!(mutated(&[4, 0, 5])["a"][2].is_null());
        assert_eq!(mutated(&[3, 0, 7])["a"][1], -1);
        // Two mutations: the second sees the first's result (the root replaced by 0).
        assert_eq!(mutated(&[3, 0, 7, 0, 0, 0]), serde_json::json!(0));
        // The root is never removed; past the end of the program nothing changes.
        assert_eq!(mutated(&[0, 0, 15]), json());
        assert_eq!(mutated(&[]), json());
    }

    #[test]
    fn byte_edits_overwrite_insert_remove_and_cut() {
        let edited = |program: &[u8]| {
            let mut p = b"abcdef".to_vec();
            edit_bytes(&mut p, &mut Reader::new(program));
            p
        };
        assert_eq!(edited(&[0, 1, 0, b'X']), b"aXcdef");
        assert_eq!(edited(&[1, 6, 0, b'!']), b"abcdef!");
        assert_eq!(edited(&[2, 0, 0, 0]), b"bcdef");
        assert_eq!(edited(&[3, 2, 0, 0]), b"ab");
    }
}
