//! Joint-limit avoidance (Liégeois): `φ(q) = ½ Σᵢ wᵢ ((qᵢ − q̄ᵢ) / (q_maxᵢ − q_minᵢ))²`, with `q̄` the
//! middle of each joint's range. Dimensionless; smallest at mid-range. Joints without limits
//! (continuous) use `[−π, π]`, see [`crate::model::joint::Joint::range`].
//! Fast path in closed form, with `sᵢ = 1/(q_maxᵢ − q_minᵢ)`: `∂φ/∂qᵢ = wᵢ sᵢ² (qᵢ − q̄ᵢ)`,
//! `∂²φ/∂qᵢ² = wᵢ sᵢ²`.

use super::quadratic::Quadratic;
use super::{Accumulator, FrameDerivatives, Term, TermContext, check_weights};
use crate::model::chain::Chain;
use crate::scalar::Scalar;

/// `½ Σ wᵢ ((qᵢ − q̄ᵢ)/(q_maxᵢ − q_minᵢ))²`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    weights: Vec<f64>,
    mid: Vec<f64>,
    inv_range: Vec<f64>,
}

impl JointLimits {
    fn quadratic(&self) -> Quadratic<'_> {
        Quadratic { weights: &self.weights, centre: &self.mid, scale: &self.inv_range }
    }

    /// From the chain's joint ranges, with per-joint weights.
    pub fn new(chain: &Chain, weights: Vec<f64>) -> crate::Result<Self> {
        check_weights("weights", &weights, chain.dof())?;
        let ranges = chain.ranges();
        for (k, &(lo, hi)) in ranges.iter().enumerate() {
            if hi <= lo {
                return Err(crate::Error::parameter(
                    format!("range of joint '{}'", chain.actuated_joint(k).name),
                    format!("[{lo}, {hi}]"),
                    "upper > lower for a joint-limit term",
                ));
            }
        }
        Ok(JointLimits {
            weights,
            mid: ranges.iter().map(|&(lo, hi)| 0.5 * (lo + hi)).collect(),
            inv_range: ranges.iter().map(|&(lo, hi)| 1.0 / (hi - lo)).collect(),
        })
    }
}

impl Term for JointLimits {
    fn name(&self) -> &str {
        "joint_limits"
    }

    fn dof(&self) -> Option<usize> {
        Some(self.weights.len())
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
