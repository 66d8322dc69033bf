//! No code: see this crate's Cargo.toml. Its dependencies' features make a workspace build
//! resolve every shared dependency exactly as the test build does.
#![forbid(unsafe_code)]
