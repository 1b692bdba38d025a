//! Exact clearance with parry3d-f64 (in progress).
