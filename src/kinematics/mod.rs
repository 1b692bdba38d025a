//! Kinematics over the generic [`crate::scalar::Scalar`]: rigid poses, forward kinematics and the geometric
//! Jacobian, the chain rule that turns point derivatives into joint derivatives, and rigid-body
//! dynamics (inverse dynamics for the torque figures).

pub mod batch;
pub mod chainrule;
pub mod dynamics;
pub mod forward;
pub mod pose;
pub mod trig;
