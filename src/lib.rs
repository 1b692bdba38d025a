//! # elude
//!
//! Real-time path tracking for redundant serial arms whose whole body avoids fixed and moving
//! obstacles: the iterative inverse geometric model of Perdereau, Passi and Drouin (RAS 2002) with an
//! extended Jacobian obtained by automatic differentiation, objective terms users write once over a
//! generic scalar, and superquadric pseudo-distance constraints checked against exact distances.
#![warn(missing_docs)]

pub mod avoidance;
pub mod chain;
pub mod chainrule;
pub mod error;
pub mod extended;
pub mod figures;
pub mod joint;
pub mod kinematics;
pub mod linalg;
pub mod nullspace;
pub mod objective;
pub mod path;
pub mod penalty;
pub mod scalar;
pub mod scenario;
pub mod scene;
pub mod solver;
pub mod suite;
pub mod task;
pub mod tracker;
pub mod urdf;

pub use chain::Chain;
pub use error::{Error, Result};
pub mod clearance;
pub mod dynamics;
pub mod obstacle;
pub mod plot;
pub mod report;
pub mod robots;
