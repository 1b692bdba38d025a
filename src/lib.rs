#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod avoidance;
pub mod control;
pub mod error;
pub mod inverse;
pub mod kinematics;
pub mod model;
pub mod runs;
pub mod scalar;

pub use control::{Controller, ControllerSettings, LimitSettings, path::Path, tracker::Tracker};
pub use error::{Error, Result};
pub use inverse::{extended::Problem, solver::Settings, solver::Solver, solver::Status, task::Task};
pub use model::chain::Chain;
pub use runs::scenario::ScenarioFile;
