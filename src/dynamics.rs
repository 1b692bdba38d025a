//! Inverse dynamics (in progress).
