//! model-description (placeholder: being written).
