//! Posture: `φ(q) = ½ Σᵢ wᵢ (qᵢ − q_restᵢ)²`. It depends on `q` alone, so the extended-Jacobian
//! method is repeatable with it on closed paths. Fast path in closed form:
//! `∂φ/∂qᵢ = wᵢ (qᵢ − q_restᵢ)`, `∂²φ/∂qᵢ² = wᵢ`.

use super::{Accumulator, FrameDerivatives, Term, TermContext, check_weights};
use crate::scalar::{Scalar, c};

/// `½ Σ wᵢ (qᵢ − q_restᵢ)²` [rad²].
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    weights: Vec<f64>,
    rest: Vec<f64>,
}

impl Posture {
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

    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let mut s = T::zero();
        for (i, (&w, &r)) in self.weights.iter().zip(&self.rest).enumerate() {
            let d = ctx.q[i] - c::<T>(r);
            s += d * d * (0.5 * w);
        }
        s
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
        for (i, (&w, &r)) in self.weights.iter().zip(&self.rest).enumerate() {
            let d = ctx.q[i] - r;
            acc.value += weight * 0.5 * w * d * d;
            acc.add_joint(i, weight, w * d, w);
        }
    }
}
