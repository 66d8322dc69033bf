//! fmi2-export (placeholder: being written).
