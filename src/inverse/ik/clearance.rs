//! The optional check that rejects IK solutions too close to obstacles (or to the robot itself).
//!
//! The IK knows nothing of obstacles: it takes any [`ClearanceCheck`]. Every
//! [`crate::avoidance::monitor::Monitor`] is one (the scene's exact clearance monitor, a
//! self-clearance monitor), evaluated with the obstacles at `t = 0`.

use crate::kinematics::forward::Frame;

/// The clearance \[m\] of a configuration: the smallest distance between the robot and what it
/// must keep away from (negative: penetration depth).
pub trait ClearanceCheck: Send + std::fmt::Debug {
    /// The clearance at `q`, whose frames (base frame, see [`crate::kinematics::forward`]) are given;
    /// `None` when nothing was measured (then the configuration is accepted).
    fn clearance(&mut self, q: &[f64], frames: &[Frame<f64>]) -> Option<f64>;
}
