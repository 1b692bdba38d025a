//! A term given by plain `f64` functions of the joint vector: `φ(q)`, and optionally its gradient
//! `∇φ(q)` and Hessian `∇²φ(q)`, for terms written outside Rust's generic scalar (e.g. in Python) or
//! taken from another library.
//!
//! Units are those of `q` (rad or m per joint); `φ` is unweighted (the objective applies the weight).
//! The functions see `q` alone (no frames, no time): a function of link positions computes them
//! itself from `q`.
//!
//! **Derivatives.** Each derivative the caller does not give is obtained by central finite differences
//! with a per-joint step `hᵢ = s · max(1, |qᵢ|)`:
//!
//! ```text
//! ∂φ/∂qᵢ    ≈ (φ(q + hᵢeᵢ) − φ(q − hᵢeᵢ)) / 2hᵢ                           s = ε^(1/3) ≈ 6.1e-6 (2n values)
//! ∂²φ/∂qᵢ∂qⱼ ≈ (∂φ/∂qⱼ(q + hᵢeᵢ) − ∂φ/∂qⱼ(q − hᵢeᵢ)) / 2hᵢ, symmetrised   s = ε^(1/3) (2n gradients, when the gradient is given)
//! ∂²φ/∂qᵢ²   ≈ (φ(q + hᵢeᵢ) − 2φ(q) + φ(q − hᵢeᵢ)) / hᵢ²                   s = ε^(1/4) ≈ 1.2e-4
//! ∂²φ/∂qᵢ∂qⱼ ≈ (φ(++) − φ(+−) − φ(−+) + φ(−−)) / 4hᵢhⱼ                      s = ε^(1/4) (2n² + 1 values in all)
//! ```
//!
//! (`ε` the `f64` machine epsilon; the steps balance truncation `O(h²)` against rounding `O(ε/h)`,
//! `O(ε/h²)` for the second differences.) Relative accuracy is about `1e-10` for a gradient and `1e-7`
//! to `1e-8` for a Hessian of a smooth function of unit scale: enough for the solver's tolerance, but
//! each evaluation costs `2n` to `2n² + 1` calls of the value function, so such a term is much slower
//! than a built-in one. The Hessian is computed only when the solver asks for it.
//!
//! **Generic scalars.** [`Term::value`] on dual numbers is the second-order Taylor expansion about the
//! real part, `φ(q₀) + ∇φ·δ + ½ δᵀ∇²φ δ` with `δ = q − q₀` (a pure dual), which is exact for the first
//! and second derivatives that [`crate::scalar::Dual64`] and [`crate::scalar::HyperDual64`] carry; so
//! the automatic-differentiation reference of [`crate::inverse::extended`] sees the same derivatives as
//! the fast path [`Term::derivatives`].
//!
//! The functions should return finite values; a non-finite one reaches the solver, which then reports
//! a non-converged status rather than a command.

use std::sync::Mutex;

use super::{Accumulator, FrameDerivatives, Term, TermContext};
use crate::error::{Error, Result};
use crate::scalar::Scalar;

/// `φ(q)`.
pub type ValueFn = Box<dyn Fn(&[f64]) -> f64 + Send + Sync>;
/// `∇φ(q)` written into the second argument (length n).
pub type GradientFn = Box<dyn Fn(&[f64], &mut [f64]) + Send + Sync>;
/// `∇²φ(q)` written into the second argument (n × n, row-major; only the upper triangle `i ≤ j` is
/// read, `out[i·n + j]`).
pub type HessianFn = Box<dyn Fn(&[f64], &mut [f64]) + Send + Sync>;

/// Step factor of the first differences, `ε^(1/3)`.
const STEP_FIRST: f64 = 6.055454452393343e-6;
/// Step factor of the second differences of values, `ε^(1/4)`.
const STEP_SECOND: f64 = 1.220703125e-4;

#[derive(Debug, Default)]
struct Scratch {
    base: Vec<f64>,
    q: Vec<f64>,
    grad: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
    hess: Vec<f64>,
}

/// A term of `n` joints given by `f64` functions (see the module documentation).
pub struct FunctionTerm {
    name: String,
    n: usize,
    value: ValueFn,
    gradient: Option<GradientFn>,
    hessian: Option<HessianFn>,
    scratch: Mutex<Scratch>,
}

impl std::fmt::Debug for FunctionTerm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FunctionTerm")
            .field("name", &self.name)
            .field("n", &self.n)
            .field("gradient", &if self.gradient.is_some() { "given" } else { "finite differences" })
            .field("hessian", &if self.hessian.is_some() { "given" } else { "finite differences" })
            .finish()
    }
}

impl FunctionTerm {
    /// A term named `name` for a robot of `n ≥ 1` joints with value `value` and, when given, its
    /// gradient and Hessian (otherwise finite differences, see the module documentation).
    pub fn new(
        name: impl Into<String>,
        n: usize,
        value: ValueFn,
        gradient: Option<GradientFn>,
        hessian: Option<HessianFn>,
    ) -> Result<Self> {
        if n == 0 {
            return Err(Error::parameter("joints of a function term", n, "at least 1"));
        }
        let scratch = Scratch {
            base: vec![0.0; n],
            q: vec![0.0; n],
            grad: vec![0.0; n],
            plus: vec![0.0; n],
            minus: vec![0.0; n],
            hess: vec![0.0; n * n],
        };
        Ok(FunctionTerm { name: name.into(), n, value, gradient, hessian, scratch: Mutex::new(scratch) })
    }

    /// Whether the gradient is given (`false`: finite differences).
    pub fn has_gradient(&self) -> bool {
        self.gradient.is_some()
    }

    /// Whether the Hessian is given (`false`: finite differences).
    pub fn has_hessian(&self) -> bool {
        self.hessian.is_some()
    }

    /// `φ(q)`.
    pub fn eval(&self, q: &[f64]) -> f64 {
        (self.value)(q)
    }

    /// `∇φ(q)` into `out` (length n), given or by central differences; `work` has length n.
    fn gradient_into(&self, q: &[f64], work: &mut [f64], out: &mut [f64]) {
        if let Some(g) = &self.gradient {
            g(q, out);
            return;
        }
        work.copy_from_slice(q);
        for i in 0..self.n {
            let h = STEP_FIRST * q[i].abs().max(1.0);
            work[i] = q[i] + h;
            let fp = (self.value)(work);
            work[i] = q[i] - h;
            let fm = (self.value)(work);
            work[i] = q[i];
            out[i] = (fp - fm) / (2.0 * h);
        }
    }

    /// `∇φ(q)` (allocates; for tests and callers outside the solver).
    pub fn gradient(&self, q: &[f64]) -> Vec<f64> {
        let mut s = self.lock();
        let mut out = vec![0.0; self.n];
        self.gradient_into(q, &mut s.q, &mut out);
        out
    }

    /// `∇²φ(q)`, n × n row-major, symmetric (allocates; for tests and callers outside the solver).
    pub fn hessian(&self, q: &[f64]) -> Vec<f64> {
        let mut s = self.lock();
        let mut out = vec![0.0; self.n * self.n];
        self.hessian_into(q, &mut s, &mut out, None);
        let n = self.n;
        for i in 0..n {
            for j in 0..i {
                out[i * n + j] = out[j * n + i];
            }
        }
        out
    }

    /// The upper triangle (`i ≤ j`, `out[i·n + j]`) of `∇²φ(q)`: given, or by differences of the
    /// gradient when that is given, or by second differences of the value. `f0` is `φ(q)` if known.
    fn hessian_into(&self, q: &[f64], s: &mut Scratch, out: &mut [f64], f0: Option<f64>) {
        let n = self.n;
        if let Some(h) = &self.hessian {
            h(q, out);
            return;
        }
        let Scratch { q: work, plus, minus, .. } = s;
        work.copy_from_slice(q);
        if let Some(g) = &self.gradient {
            for i in 0..n {
                let h = STEP_FIRST * q[i].abs().max(1.0);
                work[i] = q[i] + h;
                g(work, plus);
                work[i] = q[i] - h;
                g(work, minus);
                work[i] = q[i];
                // Column i of the Hessian; symmetrised into the upper triangle.
                for j in 0..n {
                    let d = (plus[j] - minus[j]) / (2.0 * h);
                    let (r, c) = if j < i { (j, i) } else { (i, j) };
                    if j == i {
                        out[r * n + c] = d;
                    } else if j < i {
                        out[r * n + c] = 0.5 * (out[r * n + c] + d);
                    } else {
                        out[r * n + c] = d;
                    }
                }
            }
            return;
        }
        let f0 = f0.unwrap_or_else(|| (self.value)(q));
        let steps = |i: usize| STEP_SECOND * q[i].abs().max(1.0);
        for i in 0..n {
            let hi = steps(i);
            work[i] = q[i] + hi;
            let fp = (self.value)(work);
            work[i] = q[i] - hi;
            let fm = (self.value)(work);
            work[i] = q[i];
            out[i * n + i] = (fp - 2.0 * f0 + fm) / (hi * hi);
            for j in i + 1..n {
                let hj = steps(j);
                let mut corner = |si: f64, sj: f64| {
                    work[i] = q[i] + si * hi;
                    work[j] = q[j] + sj * hj;
                    let v = (self.value)(work);
                    work[i] = q[i];
                    work[j] = q[j];
                    v
                };
                let (pp, pm, mp, mm) =
                    (corner(1.0, 1.0), corner(1.0, -1.0), corner(-1.0, 1.0), corner(-1.0, -1.0));
                out[i * n + j] = (pp - pm - mp + mm) / (4.0 * hi * hj);
            }
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Scratch> {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Term for FunctionTerm {
    fn name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> Option<usize> {
        Some(self.n)
    }

    /// The second-order Taylor expansion about the real part (see the module documentation).
    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let n = self.n;
        let mut s = self.lock();
        let s = &mut *s;
        let mut q0 = std::mem::take(&mut s.base);
        for (a, b) in q0.iter_mut().zip(ctx.q) {
            *a = b.re();
        }
        let f0 = (self.value)(&q0);
        let mut out = T::from(f0);
        if T::NDERIV >= 1 {
            let mut grad = std::mem::take(&mut s.grad);
            self.gradient_into(&q0, &mut s.q, &mut grad);
            let d: Vec<T> = ctx.q.iter().zip(&q0).map(|(q, r)| *q - T::from(*r)).collect();
            for i in 0..n {
                out += d[i] * grad[i];
            }
            if T::NDERIV >= 2 {
                let mut hess = std::mem::take(&mut s.hess);
                self.hessian_into(&q0, s, &mut hess, Some(f0));
                for i in 0..n {
                    out += d[i] * d[i] * (0.5 * hess[i * n + i]);
                    for j in i + 1..n {
                        out += d[i] * d[j] * hess[i * n + j];
                    }
                }
                s.hess = hess;
            }
            s.grad = grad;
        }
        s.base = q0;
        out
    }

    fn has_derivatives(&self) -> bool {
        true
    }

    /// The given or finite-difference derivatives (the Hessian only when wanted).
    fn derivatives(
        &self,
        ctx: &TermContext<'_, f64>,
        _kin: &FrameDerivatives,
        weight: f64,
        acc: &mut Accumulator<'_>,
    ) {
        let n = self.n;
        let q = ctx.q;
        let mut s = self.lock();
        let s = &mut *s;
        let f0 = (self.value)(q);
        acc.value += weight * f0;
        let mut grad = std::mem::take(&mut s.grad);
        self.gradient_into(q, &mut s.q, &mut grad);
        for (a, g) in acc.grad.iter_mut().zip(&grad) {
            *a += weight * g;
        }
        s.grad = grad;
        if acc.wants_hessian() {
            let mut hess = std::mem::take(&mut s.hess);
            self.hessian_into(q, s, &mut hess, Some(f0));
            // acc.hess holds the upper triangle column-major: entry (r, c), r ≤ c, at r + n·c.
            for r in 0..n {
                for c in r..n {
                    acc.hess[r + n * c] += weight * hess[r * n + c];
                }
            }
            s.hess = hess;
        }
    }
}
