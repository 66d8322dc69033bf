//! fmu-controller (placeholder: being written).
