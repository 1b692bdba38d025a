//! What the controller measures at every tick on the command it sends: the exact clearance, and how
//! far the constraints' promise fell short of it. Distances in metres, frames in the base frame.

use crate::kinematics::forward::Frame;
use crate::kinematics::pose::Pose;

/// Something evaluated at every tick on the command's frames, e.g. the exact clearance.
pub trait Monitor: Send + std::fmt::Debug {
    /// The clearance [m] (negative: penetration) at time `t` for the arm whose frames are given, with
    /// the obstacles at `poses` (indexed as the controller's obstacles; empty: each obstacle's own
    /// motion at `t`), and the largest gap between what the constraints promised and what the exact
    /// distance delivered (`None` when not measured).
    fn observe(&mut self, t: f64, q: &[f64], frames: &[Frame<f64>], poses: &[Pose]) -> Observation;
}

/// What a [`Monitor`] measured at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Exact clearance [m] between the link capsules and the obstacles (negative: penetration depth).
    pub clearance: Option<f64>,
    /// Largest shortfall [m] of the exact clearance below the margin the constraints claim to keep, over
    /// the constraints that are satisfied (`h ≤ 0`); positive means the pseudo-distance over-promised.
    pub promise_gap: Option<f64>,
}
