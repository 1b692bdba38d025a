#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod accuracy;
pub mod avoidance;
pub mod bodies;
pub mod chain;
pub mod chainrule;
pub mod control;
pub mod error;
pub mod extended;
pub mod figures;
pub mod joint;
pub mod kinematics;
pub mod linalg;
pub mod nullspace;
pub mod objective;
pub mod pair_distance;
pub mod path;
pub mod penalty;
pub mod scalar;
pub mod scenario;
pub mod scene;
pub mod solver;
pub mod srdf;
pub mod suite;
pub mod task;
pub mod tracker;
pub mod urdf;

pub use chain::Chain;
pub use control::{Controller, ControllerSettings, LimitSettings};
pub use error::{Error, Result};
pub mod clearance;
pub mod dynamics;
pub mod obstacle;
pub mod plot;
pub mod report;
pub mod robots;
