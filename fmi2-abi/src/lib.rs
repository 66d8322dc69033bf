//! fmi2-abi (placeholder: being written).
