//! Minimum joint displacement between samples (paper eq. 47, with the square the paper omits):
//! `φ(q) = ½ Σᵢ μᵢ (qᵢ − qᵢ(k−1))²`, `k` the path sample (not the iteration).
//!
//! It depends on the previous sample, so it is not repeatable on closed paths. Fast path in closed form:
//! `∂φ/∂qᵢ = μᵢ (qᵢ − qᵢ(k−1))`, `∂²φ/∂qᵢ² = μᵢ`.

use super::quadratic::Quadratic;
use super::{Accumulator, FrameDerivatives, Term, TermContext, check_weights};
use crate::scalar::Scalar;

/// `½ Σ μᵢ (qᵢ − qᵢ(k−1))²` \[rad²\].
#[derive(Debug, Clone, PartialEq)]
pub struct MinDisplacement {
    mu: Vec<f64>,
}

impl MinDisplacement {
    /// With per-joint weights `μ` (finite; one per degree of freedom, which
    /// [`crate::inverse::extended::Problem::validate`] checks against the robot).
    pub fn new(mu: Vec<f64>) -> crate::Result<Self> {
        check_weights("mu", &mu, mu.len())?;
        Ok(MinDisplacement { mu })
    }

    /// The weights.
    pub fn weights(&self) -> &[f64] {
        &self.mu
    }

    fn quadratic<'a>(&'a self, q_prev: &'a [f64]) -> Quadratic<'a> {
        Quadratic { weights: &self.mu, centre: q_prev, scale: &[] }
    }
}

impl Term for MinDisplacement {
    fn name(&self) -> &str {
        "min_displacement"
    }

    fn dof(&self) -> Option<usize> {
        Some(self.mu.len())
    }

    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        self.quadratic(ctx.q_prev).value(ctx)
    }

    fn has_derivatives(&self) -> bool {
        true
    }

    /// Closed form: see the module docs.
    fn derivatives(
        &self,
        ctx: &TermContext<'_, f64>,
        _kin: &FrameDerivatives,
        weight: f64,
        acc: &mut Accumulator<'_>,
    ) {
        self.quadratic(ctx.q_prev).accumulate(ctx.q, weight, acc);
    }
}
