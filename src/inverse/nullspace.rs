//! The null space of the task Jacobian, as a smooth function of `q` that automatic differentiation
//! can follow (paper eqs. 2–5).
//!
//! A basis recomputed from scratch at every iterate can flip or rotate, which makes the extended task
//! vector `F(q)` discontinuous and its Jacobian wrong. elude therefore keeps a **reference basis**
//! `N₀` (n × r, r = n − m, orthonormal columns) fixed during a path sample, and uses
//!
//! ```text
//! N(q) = (I − J⁺J)(q) · N₀ ,   J⁺J = Jᵀ (J Jᵀ)⁻¹ J
//! ```
//!
//! which is smooth in `q` and spans ker J(q) as long as `N₀` is not orthogonal to it. Since the
//! projector is symmetric, the optimality term of `F` is
//!
//! ```text
//! N(q)ᵀ ∇φ = N₀ᵀ (∇φ − Jᵀ (J Jᵀ)⁻¹ J ∇φ)
//! ```
//!
//! (one m × m Cholesky solve, no SVD), written once over the generic scalar so that its derivative
//! comes from dual numbers. The optimality condition `N(q)ᵀ ∇φ = 0` does not depend on the basis:
//! for any full-rank basis it says that the projection of `∇φ` onto ker J vanishes.
//!
//! Between samples, `N₀` is carried to the new configuration by the same projection followed by
//! Gram–Schmidt, so it changes continuously along the path; faer's SVD ([`crate::inverse::linalg::null_space`])
//! gives the initial basis and replaces the carried one if it degenerates.

use nalgebra::DMatrix;

use crate::scalar::Scalar;

/// Largest task dimension (a full pose).
pub const MAX_TASK: usize = 6;

/// The task Jacobian lost rank: `J Jᵀ` has a pivot below `tol · max diag`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankDeficient;

/// Cholesky factor of the m × m Gram matrix `J Jᵀ`, lower triangular, over the generic scalar.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Gram<T> {
    l: [[T; MAX_TASK]; MAX_TASK],
    m: usize,
}

/// Relative pivot threshold of `J Jᵀ` below which the Jacobian counts as rank-deficient.
pub const RANK_TOL: f64 = 1e-20;

impl<T: Scalar> Gram<T> {
    /// An empty factor, to be filled by [`Gram::factor`].
    #[inline(always)]
    pub(crate) fn empty() -> Self {
        Gram { l: [[T::zero(); MAX_TASK]; MAX_TASK], m: 0 }
    }

    /// `J` is m × n, column-major: `jac[i + m * j]`.
    #[inline(always)]
    pub(crate) fn new(jac: &[T], m: usize, n: usize) -> Result<Self, RankDeficient> {
        let mut g = Self::empty();
        g.factor(jac, m, n)?;
        Ok(g)
    }

    /// Factors `J Jᵀ` in place (no copy of the factor on return).
    #[inline(always)]
    pub(crate) fn factor(&mut self, jac: &[T], m: usize, n: usize) -> Result<(), RankDeficient> {
        self.m = m;
        let l = &mut self.l;
        let entry = |a: usize, b: usize| {
            let mut s = T::zero();
            for col in jac.chunks_exact(m).take(n) {
                s += col[a] * col[b];
            }
            s
        };
        // The diagonal first: the pivot test is relative to its largest entry.
        let mut diag = [T::zero(); MAX_TASK];
        let mut dmax = 0.0f64;
        for (a, d) in diag.iter_mut().enumerate().take(m) {
            *d = entry(a, a);
            dmax = dmax.max(d.re());
        }
        if !(dmax > 0.0 && dmax.is_finite()) {
            return Err(RankDeficient);
        }
        for a in 0..m {
            for b in 0..=a {
                let mut s = if a == b { diag[a] } else { entry(a, b) };
                for k in 0..b {
                    s -= l[a][k] * l[b][k];
                }
                if a == b {
                    if s.re() <= RANK_TOL * dmax {
                        return Err(RankDeficient);
                    }
                    l[a][a] = s.sqrt();
                } else {
                    l[a][b] = s / l[b][b];
                }
            }
        }
        Ok(())
    }

    /// Solves `(J Jᵀ) x = b` in place.
    #[inline(always)]
    pub(crate) fn solve(&self, b: &mut [T; MAX_TASK]) {
        let m = self.m;
        for a in 0..m {
            let mut s = b[a];
            for k in 0..a {
                s -= self.l[a][k] * b[k];
            }
            b[a] = s / self.l[a][a];
        }
        for a in (0..m).rev() {
            let mut s = b[a];
            for k in a + 1..m {
                s -= self.l[k][a] * b[k];
            }
            b[a] = s / self.l[a][a];
        }
    }
}

/// Projects `v` (length n) onto ker J in place: `v ← v − Jᵀ (J Jᵀ)⁻¹ J v`.
///
/// `jac` is m × n column-major. Fails when `J` is rank-deficient.
#[inline]
pub fn project<T: Scalar>(jac: &[T], m: usize, v: &mut [T]) -> Result<(), RankDeficient> {
    let n = v.len();
    let mut gram = Gram::empty();
    gram.factor(jac, m, n)?;
    project_with(&gram, jac, v);
    Ok(())
}

#[inline(always)]
pub(crate) fn project_with<T: Scalar>(gram: &Gram<T>, jac: &[T], v: &mut [T]) {
    let m = gram.m;
    let n = v.len();
    let mut jv = [T::zero(); MAX_TASK];
    for a in 0..m {
        let mut s = T::zero();
        for j in 0..n {
            s += jac[a + m * j] * v[j];
        }
        jv[a] = s;
    }
    gram.solve(&mut jv);
    for j in 0..n {
        let mut s = T::zero();
        for a in 0..m {
            s += jac[a + m * j] * jv[a];
        }
        v[j] -= s;
    }
}

/// The optimality term `z = N(q)ᵀ g = N₀ᵀ (I − J⁺J) g` (length r).
///
/// `jac`: m × n column-major; `g`: the gradient ∇φₑ (length n), overwritten by its projection;
/// `n0`: the reference basis, n × r; `out`: length r.
#[inline]
pub fn reduced_gradient<T: Scalar>(
    jac: &[T],
    m: usize,
    g: &mut [T],
    n0: &DMatrix<f64>,
    out: &mut [T],
) -> Result<(), RankDeficient> {
    project(jac, m, g)?;
    reduced_from_projected(g, n0, out);
    Ok(())
}

/// [`reduced_gradient`] with the factor of `J Jᵀ` already made.
#[inline]
pub(crate) fn reduced_gradient_with<T: Scalar>(
    gram: &Gram<T>,
    jac: &[T],
    g: &mut [T],
    n0: &DMatrix<f64>,
    out: &mut [T],
) {
    project_with(gram, jac, g);
    reduced_from_projected(g, n0, out);
}

/// `out = N₀ᵀ g` for a projected gradient `g`.
#[inline(always)]
fn reduced_from_projected<T: Scalar>(g: &[T], n0: &DMatrix<f64>, out: &mut [T]) {
    let n = g.len();
    for (c, o) in out.iter_mut().enumerate() {
        let col = n0.column(c);
        let mut s = T::zero();
        for j in 0..n {
            s += g[j] * col[j];
        }
        *o = s;
    }
}

/// Carries the reference basis `n0` (n × r) to the configuration whose Jacobian is `jac` (m × n,
/// column-major): each column is projected onto ker J, then the columns are orthonormalised by
/// modified Gram–Schmidt. Returns the smallest column norm met before normalisation (1 when the basis
/// was already exact, near 0 when it has lost a direction); `scratch` has length n.
pub fn carry(
    jac: &[f64],
    m: usize,
    n0: &mut DMatrix<f64>,
    scratch: &mut [f64],
) -> Result<f64, RankDeficient> {
    let gram = Gram::new(jac, m, n0.nrows())?;
    Ok(carry_with(&gram, jac, n0, scratch))
}

/// [`carry`] with the factor of `J Jᵀ` already made.
pub(crate) fn carry_with(gram: &Gram<f64>, jac: &[f64], n0: &mut DMatrix<f64>, scratch: &mut [f64]) -> f64 {
    let (n, r) = n0.shape();
    let mut worst = f64::INFINITY;
    for c in 0..r {
        scratch.copy_from_slice(n0.column(c).as_slice());
        project_with(gram, jac, scratch);
        for p in 0..c {
            let d: f64 = (0..n).map(|j| scratch[j] * n0[(j, p)]).sum();
            for j in 0..n {
                scratch[j] -= d * n0[(j, p)];
            }
        }
        let norm = scratch.iter().map(|v| v * v).sum::<f64>().sqrt();
        worst = worst.min(norm);
        if norm > 0.0 {
            for j in 0..n {
                n0[(j, c)] = scratch[j] / norm;
            }
        }
    }
    if r == 0 { 1.0 } else { worst }
}
