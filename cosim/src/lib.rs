//! cosim (placeholder: being written).
