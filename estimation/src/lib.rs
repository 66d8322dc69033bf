//! estimation (placeholder: being written).
