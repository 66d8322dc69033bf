//! `fmi-interop` holds no code, only tests (`tests/rust_fmi.rs`): the packed FMUs of both FMI
//! versions loaded by the `fmi` crate (rust-fmi, an importer written independently of this
//! project), stepped in the speed loop, and compared bit for bit with `fopid sim`.
#![forbid(unsafe_code)]
