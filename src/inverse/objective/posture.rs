//! Posture: `φ(q) = ½ Σᵢ wᵢ (qᵢ − q_restᵢ)²`. It depends on `q` alone, so the extended-Jacobian
//! method is repeatable with it on closed paths. Fast path in closed form:
//! `∂φ/∂qᵢ = wᵢ (qᵢ − q_restᵢ)`, `∂²φ/∂qᵢ² = wᵢ`.

use super::quadratic::Quadratic;
use super::{Accumulator, FrameDerivatives, Term, TermContext, check_weights};
use crate::scalar::Scalar;

/// `½ Σ wᵢ (qᵢ − q_restᵢ)²` \[rad²\].
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    weights: Vec<f64>,
    rest: Vec<f64>,
}

impl Posture {
    fn quadratic(&self) -> Quadratic<'_> {
        Quadratic { weights: &self.weights, centre: &self.rest, scale: &[] }
    }

    /// With per-joint weights and the rest posture (same lengths, finite).
    pub fn new(weights: Vec<f64>, rest: Vec<f64>) -> crate::Result<Self> {
        check_weights("weights", &weights, rest.len())?;
        crate::error::check_finite("rest", &rest)?;
        Ok(Posture { weights, rest })
    }
}

impl Term for Posture {
    fn name(&self) -> &str {
        "posture"
    }

    fn dof(&self) -> Option<usize> {
        Some(self.rest.len())
    }

    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        self.quadratic().value(ctx)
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
        self.quadratic().accumulate(ctx.q, weight, acc);
    }
}
