//! fmu-plant (placeholder: being written).
