//! The shape shared by the joint-space quadratic terms (minimum displacement, posture, joint
//! limits): `φ(q) = ½ Σᵢ wᵢ ((qᵢ − cᵢ) sᵢ)²` with a per-joint centre `cᵢ` and scale `sᵢ`.
//!
//! Closed-form fast path: `∂φ/∂qᵢ = wᵢ sᵢ² (qᵢ − cᵢ)`, `∂²φ/∂qᵢ² = wᵢ sᵢ²` (diagonal). With
//! `sᵢ = 1` every product by the scale is exact, so a unit-scale term computes bit for bit what
//! `½ Σ wᵢ (qᵢ − cᵢ)²` written out would.

use super::{Accumulator, TermContext};
use crate::scalar::{Scalar, c};

/// The per-joint data of a quadratic term; `scale` empty means `sᵢ = 1`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quadratic<'a> {
    pub weights: &'a [f64],
    pub centre: &'a [f64],
    pub scale: &'a [f64],
}

impl Quadratic<'_> {
    #[inline(always)]
    fn scale(&self, i: usize) -> f64 {
        self.scale.get(i).copied().unwrap_or(1.0)
    }

    /// `φ(q)` over the generic scalar.
    #[inline]
    pub fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let mut s = T::zero();
        for (i, (&w, &ci)) in self.weights.iter().zip(self.centre).enumerate() {
            let d = (ctx.q[i] - c::<T>(ci)) * self.scale(i);
            s += d * d * (0.5 * w);
        }
        s
    }

    /// Adds `weight · φ`, its gradient and its diagonal Hessian to `acc`.
    #[inline]
    pub fn accumulate(&self, q: &[f64], weight: f64, acc: &mut Accumulator<'_>) {
        for (i, (&w, &ci)) in self.weights.iter().zip(self.centre).enumerate() {
            let s = self.scale(i);
            let d = q[i] - ci;
            acc.value += weight * 0.5 * w * (d * s) * (d * s);
            acc.add_joint(i, weight, w * s * s * d, w * s * s);
        }
    }
}
