//! Avoidance: obstacle shapes and motions, penalty functions, the anti-collision constraints turned
//! into objective terms, exact clearance, the scene that owns a run's obstacles, and the distances
//! between pairs of link bodies.

pub mod arm;
pub mod clearance;
pub mod constraint;
pub mod monitor;
pub mod obstacle;
pub mod pair_distance;
pub mod penalty;
pub mod scene;
pub mod self_collision;
