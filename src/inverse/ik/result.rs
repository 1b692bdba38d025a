//! What one IK solve reports ([`IkResult`]); the configuration itself is read from
//! [`crate::inverse::ik::Ik::solution`], so that the report is a plain `Copy` value and the solve
//! allocates nothing.

use std::time::Duration;

/// Whether a solve found a configuration: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IkStatus {
    /// A configuration within the limits reaches the target to the tolerances (and, with a
    /// clearance check, keeps the margin).
    Solved,
    /// None was found within the budget; [`crate::inverse::ik::Ik::solution`] holds the configuration
    /// with the smallest error met (within the limits, never NaN).
    NotFound,
}

impl IkStatus {
    /// The name printed by the CLI (`solved`, `not_found`).
    pub fn name(self) -> &'static str {
        match self {
            IkStatus::Solved => "solved",
            IkStatus::NotFound => "not_found",
        }
    }
}

/// The report of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkResult {
    /// Solved or not.
    pub status: IkStatus,
    /// Position error `|p_d − p|` of the returned configuration \[m\].
    pub position_error: f64,
    /// Orientation error (angle of `R_d Rᵀ`) of the returned configuration \[rad\]; 0 for position
    /// and planar tasks.
    pub orientation_error: f64,
    /// Attempts made (the first from the seed).
    pub attempts: usize,
    /// Levenberg–Marquardt iterations over all attempts.
    pub iterations: usize,
    /// Configurations that reached the target to the tolerances, including those rejected by the
    /// clearance check.
    pub solutions: usize,
    /// Of these, how many the clearance check rejected.
    pub rejected: usize,
    /// The clearance \[m\] of the returned configuration, when a check is attached and measured it.
    pub clearance: Option<f64>,
    /// Wall time of the solve.
    pub elapsed: Duration,
}

impl IkResult {
    /// Whether the status is [`IkStatus::Solved`].
    pub fn solved(&self) -> bool {
        self.status == IkStatus::Solved
    }
}
