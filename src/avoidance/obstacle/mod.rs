//! Obstacles: superquadric surface functions (paper section 4.1, Appendix A) in their own frames, and
//! their motion over time (section 5).
//!
//! A robot point `x` (base frame) is tested against an obstacle by `shape.surface(&pose.to_local(&x))`,
//! with `pose = motion.pose(t)`: negative inside, zero on the surface, positive outside (eq. 36).

pub mod enclosing;
pub mod motion;
pub mod superquadric;

pub use enclosing::{Enclosed, EnclosingFit};
pub use motion::{CosineBlend, Motion, MotionSpec, Pose, PoseParams, SampledMotion, Static, Waypoints};
pub use superquadric::{Quadric, Superquadric};
