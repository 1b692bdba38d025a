//! Obstacles: superquadric surface functions and their motion over time.

pub mod motion;
pub mod superquadric;
