//! Control: the per-tick [`Controller`] with hard joint limits, the limits themselves and the
//! limited step that enforces them (saturation in the null space).
//!
//! The path [`tracker::Tracker`] is a driver over the controller: one code path for a
//! precomputed path and for a loop with sensed targets and obstacles.

pub mod controller;
pub mod limits;
pub mod path;
pub mod saturation;
pub mod tracker;
pub mod viability;

pub use controller::{Controller, ControllerSettings, Faults, Monitor, Observation, Tick, Twist};
pub use limits::{Bounds, LimitSettings, Limited};
