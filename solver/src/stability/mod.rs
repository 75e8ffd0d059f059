//! Complex modes (placeholder while building).
