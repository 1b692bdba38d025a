//! Penalty functions turning an inequality constraint `h(q) ≤ 0` into an objective term
//! `α p(h(q))` (paper section 3.1, eqs. 28–32).
//!
//! * external (eq. 29): `p(h) = h² Γ(h)` — zero while the constraint holds, acts only once violated
//!   (C¹ at 0);
//! * internal (eq. 31): `p(h) = −1/h` for `h < 0` — a barrier acting everywhere;
//! * limited internal (eq. 32): `p(h) = ½ (1/h − 1/h₀)²` for `h₀ < h < 0`, `0` for `h ≤ h₀` — a barrier
//!   acting only within the range `h₀ < 0` (C¹ but not C² at `h₀`, so `J_e` jumps there).
//!
//! The internal penalties are undefined for `h ≥ 0`. elude defines them there as a large, finite
//! barrier: past `h_b = −δ` (`δ` = [`BARRIER_DELTA`]) `p` continues as its second-order Taylor
//! polynomial at `h_b`, which is C² at `h_b`, finite, increasing, and steep (`p'(h_b) = 1/δ²` for the
//! internal penalty). A constraint with `h ≥ 0` is reported as violated by the term that holds it.

use crate::error::{Error, Result};
use crate::scalar::{Scalar, c};

/// Where the internal penalties switch to their finite quadratic continuation: `h_b = −δ`.
pub const BARRIER_DELTA: f64 = 1e-4;

/// A penalty function: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Penalty {
    /// `h² Γ(h)` (eq. 29).
    External,
    /// `−1/h` (eq. 31).
    Internal,
    /// `½ (1/h − 1/h₀)²` on `h₀ < h < 0` (eq. 32).
    LimitedInternal {
        /// Range of influence `h₀ < 0`.
        h0: f64,
    },
}

impl Penalty {
    /// Checks `h₀ < 0` (finite) for the limited internal penalty.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Penalty::LimitedInternal { h0 } if !(h0 < 0.0 && h0.is_finite()) => Err(Error::parameter(
                "penalty.h0",
                h0,
                "a finite h0 < 0 (the constraint's range of influence; h <= h0 means no effect)",
            )),
            _ => Ok(()),
        }
    }

    /// Whether `h` violates the constraint as this penalty understands it: `h ≥ 0` for the barriers
    /// (they are undefined there), `h > 0` for the external penalty.
    pub fn violated(&self, h: f64) -> bool {
        match self {
            Penalty::External => h > 0.0,
            _ => h >= 0.0,
        }
    }

    /// `p(h)`, generic over the scalar.
    #[inline]
    pub fn apply<T: Scalar>(&self, h: T) -> T {
        let hr = h.re();
        match *self {
            Penalty::External => {
                if hr > 0.0 {
                    h * h
                } else {
                    T::zero()
                }
            }
            Penalty::Internal => {
                if hr < -BARRIER_DELTA {
                    -h.recip()
                } else {
                    // Taylor at h_b = −δ of −1/h: 1/δ + (h + δ)/δ² + (h + δ)²/δ³.
                    let d = BARRIER_DELTA;
                    let u = h + c::<T>(d);
                    c::<T>(1.0 / d) + u * (1.0 / (d * d)) + u * u * (1.0 / (d * d * d))
                }
            }
            Penalty::LimitedInternal { h0 } => {
                if hr <= h0 {
                    T::zero()
                } else if hr < -BARRIER_DELTA {
                    let w = h.recip() - c::<T>(1.0 / h0);
                    w * w * 0.5
                } else {
                    // Taylor at h_b = −δ of ½(1/h − 1/h₀)²:
                    // p = ½w², p' = −w/h², p'' = 1/h⁴ + 2w/h³, with w = 1/h_b − 1/h₀.
                    let hb = -BARRIER_DELTA;
                    let w = 1.0 / hb - 1.0 / h0;
                    let p0 = 0.5 * w * w;
                    let p1 = -w / (hb * hb);
                    let p2 = 1.0 / hb.powi(4) + 2.0 * w / hb.powi(3);
                    let u = h - c::<T>(hb);
                    c::<T>(p0) + u * p1 + u * u * (0.5 * p2)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::HyperDual64;

    fn derivs(p: &Penalty, h: f64) -> (f64, f64, f64) {
        let x = p.apply(HyperDual64::new(h, 1.0, 1.0, 0.0));
        (x.re, x.eps1, x.eps1eps2)
    }

    #[test]
    fn barriers_are_c2_at_the_switch_and_finite_beyond() {
        for p in [Penalty::Internal, Penalty::LimitedInternal { h0: -0.1875 }] {
            let hb = -BARRIER_DELTA;
            let a = derivs(&p, hb - 1e-12);
            let b = derivs(&p, hb + 1e-12);
            approx::assert_relative_eq!(a.0, b.0, max_relative = 1e-6);
            approx::assert_relative_eq!(a.1, b.1, max_relative = 1e-6);
            approx::assert_relative_eq!(a.2, b.2, max_relative = 1e-6);
            for h in [0.0, 1.0, 1e6] {
                let (v, d, _) = derivs(&p, h);
                assert!(v.is_finite() && d.is_finite() && d > 0.0);
                assert!(p.violated(h));
            }
        }
        assert_eq!(Penalty::LimitedInternal { h0: -0.5 }.apply(-0.6), 0.0);
        assert!(Penalty::LimitedInternal { h0: 0.0 }.validate().is_err());
        assert_eq!(Penalty::External.apply(-1.0), 0.0);
        assert_eq!(Penalty::External.apply(2.0), 4.0);
    }
}
