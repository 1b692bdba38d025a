//! The robot model: the serial chain and its joints, the URDF and SRDF loaders, the built-in robots
//! and the links' collision bodies. Nothing here depends on `q`; state lives with the algorithms.

pub mod bodies;
pub mod chain;
pub mod joint;
pub mod joint_limits;
pub mod robots;
pub mod srdf;
pub mod urdf;
