//! The inverse model: tasks and their errors, the null space of the task Jacobian, the paper's
//! extended task vector, the iterative solver, the objective terms, and the small dense linear
//! algebra they share.

pub mod extended;
pub mod ik;
pub mod linalg;
pub mod nullspace;
pub mod objective;
pub mod solver;
pub mod task;
