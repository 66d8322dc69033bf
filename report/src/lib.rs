//! report (placeholder: being written).
