//! The dense linear algebra elude delegates to faer: the numerical null-space basis (SVD) and the
//! allocation-free LU solve of the extended Jacobian. faer appears in this module only.
//!
//! Matrices cross the boundary as nalgebra `DMatrix<f64>` (column-major), viewed by faer without copy.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{MatMut, MatRef, Par};
use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// An orthonormal basis of the null space of `jac` (m × n) from its full SVD, and the numerical
/// rank: singular values below `max(m, n) · σ_max · 2⁻⁵²` count as zero.
///
/// The basis is the last `n − rank` right singular vectors, as columns of an `n × (n − rank)` matrix.
pub fn null_space(jac: &DMatrix<f64>) -> Result<(DMatrix<f64>, usize)> {
    let (m, n) = jac.shape();
    if jac.iter().any(|v| !v.is_finite()) {
        return Err(Error::parameter("jacobian", "non-finite entry", "finite entries"));
    }
    let view = MatRef::from_column_major_slice(jac.as_slice(), m, n);
    let svd =
        view.svd().map_err(|e| Error::parameter("jacobian", format!("{e:?}"), "an SVD that converges"))?;
    let s = svd.S().column_vector();
    let smax = (0..s.nrows()).map(|i| s[i].abs()).fold(0.0, f64::max);
    let tol = (m.max(n) as f64) * smax * f64::EPSILON;
    let rank = (0..s.nrows()).filter(|&i| s[i].abs() > tol).count();
    let v = svd.V();
    let basis = DMatrix::from_fn(n, n - rank, |i, j| v[(i, rank + j)]);
    Ok((basis, rank))
}

/// [`null_space`] without allocation: the full SVD of an `m × n` matrix into buffers reserved once.
pub struct NullSpace {
    m: usize,
    n: usize,
    s: Vec<f64>,
    /// The right singular vectors, `n × n` column-major.
    v: Vec<f64>,
    rank: usize,
    mem: MemBuffer,
}

impl std::fmt::Debug for NullSpace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NullSpace").field("m", &self.m).field("n", &self.n).finish_non_exhaustive()
    }
}

impl NullSpace {
    /// A workspace for `m × n` matrices; all memory is reserved here.
    pub fn new(m: usize, n: usize) -> Self {
        use faer::linalg::svd::{ComputeSvdVectors, svd_scratch};
        let req = svd_scratch::<f64>(
            m,
            n,
            ComputeSvdVectors::No,
            ComputeSvdVectors::Full,
            Par::Seq,
            Default::default(),
        );
        NullSpace { m, n, s: vec![0.0; m.min(n)], v: vec![0.0; n * n], rank: 0, mem: MemBuffer::new(req) }
    }

    /// The SVD of `jac` (`m × n`, column-major); returns the numerical rank as [`null_space`] does.
    pub fn compute(&mut self, jac: &[f64]) -> Result<usize> {
        use faer::linalg::svd::svd;
        let (m, n) = (self.m, self.n);
        if jac.len() != m * n || jac.iter().any(|v| !v.is_finite()) {
            return Err(Error::parameter("jacobian", "non-finite entry", "finite entries"));
        }
        let a = MatRef::from_column_major_slice(jac, m, n);
        let v = MatMut::from_column_major_slice_mut(&mut self.v, n, n);
        let s = faer::diag::DiagMut::from_slice_mut(&mut self.s);
        svd(a, s, None, Some(v), Par::Seq, MemStack::new(&mut self.mem), Default::default())
            .map_err(|e| Error::parameter("jacobian", format!("{e:?}"), "an SVD that converges"))?;
        let smax = self.s.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let tol = (m.max(n) as f64) * smax * f64::EPSILON;
        self.rank = self.s.iter().filter(|v| v.abs() > tol).count();
        Ok(self.rank)
    }

    /// Column `c` of the basis of the last [`NullSpace::compute`] (`c < n − rank`).
    pub fn basis_column(&self, c: usize) -> &[f64] {
        let j = self.rank + c;
        &self.v[j * self.n..(j + 1) * self.n]
    }

    /// `n − rank` of the last [`NullSpace::compute`].
    pub fn dim(&self) -> usize {
        self.n - self.rank
    }
}

/// A reusable, allocation-free LU (partial pivoting) solver for square systems of a fixed size.
pub struct LuSolver {
    n: usize,
    lu: Vec<f64>,
    rhs: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    mem: MemBuffer,
    /// Whether `lu`, `perm`, `perm_inv` hold a usable factor.
    factored: bool,
    /// `a⁻¹` (column-major) from the kept factor, built on demand by [`Self::solve_by_inverse`].
    inverse: Vec<f64>,
    inverse_ready: bool,
}

impl std::fmt::Debug for LuSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LuSolver").field("n", &self.n).finish_non_exhaustive()
    }
}

impl LuSolver {
    /// A solver for `n × n` systems; all memory is reserved here.
    pub fn new(n: usize) -> Self {
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, n, Par::Seq));
        LuSolver {
            n,
            lu: vec![0.0; n * n],
            rhs: vec![0.0; n],
            perm: vec![0; n],
            perm_inv: vec![0; n],
            mem: MemBuffer::new(req),
            factored: false,
            inverse: vec![0.0; n * n],
            inverse_ready: false,
        }
    }

    /// Solves `a · x = b` in place (`b` becomes `x`): [`Self::factor`] then [`Self::solve_factored`].
    /// Returns the ratio `min |u_ii| / max |u_ii|` of the factor's pivots, a cheap conditioning
    /// indicator; `None` (and `b` untouched) when a pivot is zero or the result is not finite.
    pub fn solve(&mut self, a: &DMatrix<f64>, b: &mut [f64]) -> Option<f64> {
        let ratio = self.factor(a)?;
        self.solve_factored(b).then_some(ratio)
    }

    /// Factors `a = P⁻¹ L U` and keeps the factor for [`Self::solve_factored`]. Returns the pivot
    /// ratio `min |u_ii| / max |u_ii|`, or `None` when a pivot is zero or not finite (the kept factor
    /// is then unusable).
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Option<f64> {
        let n = self.n;
        debug_assert_eq!(a.shape(), (n, n));
        self.factored = false;
        self.inverse_ready = false;
        self.lu.copy_from_slice(a.as_slice());
        let mut lu = MatMut::from_column_major_slice_mut(&mut self.lu, n, n);
        factor::lu_in_place(
            lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        );
        let (mut umin, mut umax) = (f64::INFINITY, 0.0f64);
        for i in 0..n {
            let u = lu[(i, i)].abs();
            umin = umin.min(u);
            umax = umax.max(u);
        }
        if !(umin > 0.0 && umin.is_finite() && umax.is_finite()) {
            return None;
        }
        self.factored = true;
        Some(umin / umax)
    }

    /// Overwrites the columns of `rhs` (column-major, `n` rows, at most `n` columns) with `a⁻¹ rhs`
    /// using the kept factor; returns the buffer (moved out and back to keep the borrows apart).
    fn solve_columns(&mut self, mut rhs: Vec<f64>) -> Vec<f64> {
        let n = self.n;
        let cols = rhs.len() / n;
        let m = MatMut::from_column_major_slice_mut(&mut rhs, n, cols);
        let lu = faer::MatRef::from_column_major_slice(&self.lu, n, n);
        let perm = faer::perm::PermRef::new_checked(&self.perm, &self.perm_inv, n);
        solve::solve_in_place(lu, lu, perm, m, Par::Seq, MemStack::new(&mut self.mem));
        rhs
    }

    /// Solves with the kept factor of the last successful [`Self::factor`], in place. `false` (and `b`
    /// untouched) when there is no factor or the result is not finite.
    pub fn solve_factored(&mut self, b: &mut [f64]) -> bool {
        if !self.factored {
            return false;
        }
        self.rhs.copy_from_slice(b);
        let rhs = std::mem::take(&mut self.rhs);
        self.rhs = self.solve_columns(rhs);
        if self.rhs.iter().any(|v| !v.is_finite()) {
            return false;
        }
        b.copy_from_slice(&self.rhs);
        true
    }

    /// Builds the explicit inverse of the kept factor now (else the first
    /// [`Self::solve_by_inverse`] does); `false` when there is no factor or the inverse is not
    /// finite.
    pub fn prepare_inverse(&mut self) -> bool {
        if !self.factored {
            return false;
        }
        if !self.inverse_ready {
            let n = self.n;
            let mut eye = std::mem::take(&mut self.inverse);
            eye.fill(0.0);
            for c in 0..n {
                eye[c * n + c] = 1.0;
            }
            self.inverse = self.solve_columns(eye);
            if self.inverse.iter().any(|v| !v.is_finite()) {
                return false;
            }
            self.inverse_ready = true;
        }
        true
    }

    /// `b ← a⁻¹ b` with the kept factor, through the explicit inverse (built by one solve with the
    /// `n` columns of the identity the first time after a [`Self::factor`], then a matrix-vector
    /// product): cheaper than two triangular
    /// solves when one factor serves many right-hand sides, accurate to `cond(a)·ε` like the solve.
    /// `false` (and `b` untouched) when there is no factor or a result is not finite.
    pub fn solve_by_inverse(&mut self, b: &mut [f64]) -> bool {
        let n = self.n;
        if !self.prepare_inverse() {
            return false;
        }
        self.rhs.fill(0.0);
        for (column, &bj) in self.inverse.chunks_exact(n).zip(b.iter()) {
            for (r, &v) in self.rhs.iter_mut().zip(column) {
                *r += v * bj;
            }
        }
        if self.rhs.iter().any(|v| !v.is_finite()) {
            return false;
        }
        b.copy_from_slice(&self.rhs);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_space_of_a_wide_matrix() {
        let j = DMatrix::from_row_slice(2, 4, &[1.0, 2.0, 3.0, 4.0, 0.5, -1.0, 0.0, 2.0]);
        let (n, rank) = null_space(&j).unwrap();
        assert_eq!(rank, 2);
        assert_eq!(n.shape(), (4, 2));
        let jn = &j * &n;
        assert!(jn.amax() < 1e-14);
        let ntn = n.transpose() * &n;
        assert!((ntn - DMatrix::<f64>::identity(2, 2)).amax() < 1e-14);
    }

    #[test]
    fn lu_solves_and_reports_singularity() {
        let a = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0]);
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (&a * nalgebra::DVector::from_column_slice(&x)).iter().copied().collect();
        let mut lu = LuSolver::new(3);
        assert!(lu.solve(&a, &mut b).is_some());
        for i in 0..3 {
            approx::assert_abs_diff_eq!(b[i], x[i], epsilon = 1e-14);
        }
        let mut c: Vec<f64> = (&a * nalgebra::DVector::from_column_slice(&x)).iter().copied().collect();
        assert!(lu.factor(&a).is_some());
        for _ in 0..2 {
            let mut d = c.clone();
            assert!(lu.solve_by_inverse(&mut d));
            for i in 0..3 {
                approx::assert_abs_diff_eq!(d[i], x[i], epsilon = 1e-14);
            }
        }
        c[0] += 1.0;
        assert!(lu.solve_by_inverse(&mut c));
        let s = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0]);
        let mut b = [1.0, 1.0, 1.0];
        let r = lu.solve(&s, &mut b);
        assert!(r.is_none() || r.unwrap() < 1e-15);
    }
}
