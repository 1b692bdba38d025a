//! The limited step: the task solved within the tick box by saturation in the null space (after
//! Flacco, De Luca and Khatib, *Motion control of redundant robots under joint constraints:
//! saturation in the null space*, ICRA 2012), at position level with Gauss–Newton iterations.
//!
//! Notation: `ε(q) = x_d ⊖ f(q)` is the task residual of [`crate::inverse::task`] (m entries: metres, and
//! radians for the rotation vector of pose tasks), `D = ∂ε/∂q` (m × n; `D = −J`, `J` the task
//! Jacobian), `[lo, hi]` the tick box of [`super::limits`], `q_ref` the configuration the
//! optimisation asked for (the extended model's solution, which already contains the null-space
//! motion of the objective and of the obstacle constraints).
//!
//! From the previous command `q = q_{k−1}` (the state the arm is in: starting from the clamped
//! reference instead makes the iterates jump between corners of the box from tick to tick when the
//! reference lies outside it), each iteration takes
//!
//! ```text
//! S        saturated joints, held at their bound: δ_S = b_S − q_S
//! d        = q_ref − q on the free joints (the wanted secondary motion), 0 on S
//! Δq_free  = d + D_Wᵀ (D_W D_Wᵀ + λ² I)⁻¹ (−ε − D δ_S − D_W d)      D_W: D with the columns of S zeroed
//! Δq       = δ_S + Δq_free
//! ```
//!
//! (`λ² = λ₀² + c‖ε‖²`: a damped least-squares step, negligible at a regular configuration near the
//! target; `c = 1e-2` [1/m²] when the extended model found a solution (the tip catches up at full
//! speed after a jump), `c = 1` without one (a target out of reach: it is approached in a damped
//! way instead of through the large, sign-flipping steps that Gauss–Newton takes along the small
//! singular directions of a stretched arm). If `q + Δq` leaves the box, the free joint that leaves it first joins `S` and the step
//! is recomputed; when no free set makes the whole step fit, the largest fitting fraction `α Δq` of
//! the best set is taken (the task is scaled: the tip lags and catches up on later ticks; the tick's
//! iterations end there). A step that does not lower `‖ε‖₂` is halved (up to 5 times, else the
//! iteration stops where it is): Gauss–Newton alone overshoots on large residuals, e.g. a stretched
//! arm reaching for a target out of reach would chatter at its velocity limits. The task
//! keeps priority over the secondary motion: `D_W d` is removed from the task directions, so the
//! saturation limits the optimisation motion first. The first iteration runs even when `q` already
//! meets the task, so the null-space motion is carried out; the later ones correct the task alone
//! (`d = 0`), which Gauss–Newton does quadratically. The iteration stops when `‖ε‖₂ < ε_lim`, when
//! the step vanishes or contracts `‖ε‖₂` by less than half (the free joints cannot do the task this
//! tick), or after [`MAX_ITERATIONS`]; every iterate lies in the box. Cost per
//! iteration: one forward pass with frame derivatives (`O(n²)`) and at most `n + 1` Cholesky
//! factorisations of an m × m matrix; nothing is allocated.

use crate::inverse::extended::Problem;
use crate::inverse::task::{Target, Task, orientation_error};
use crate::kinematics::chainrule::FrameDerivatives;
use crate::scalar::{Dual64, Mat3};

use super::limits::{Limited, TickBox};

/// The limits whose sides of `bx` the joints of `q` lie on (to 1e-12 relative).
fn sides(bx: &TickBox, q: &[f64]) -> Limited {
    let mut limited = Limited::default();
    for i in 0..q.len() {
        let near = |b: f64| (q[i] - b).abs() <= 1e-12 * (1.0 + b.abs());
        if near(bx.lo[i]) {
            limited = limited.union(bx.side_flags(i, true));
        } else if near(bx.hi[i]) {
            limited = limited.union(bx.side_flags(i, false));
        }
    }
    limited
}

/// Gauss–Newton iterations per tick at most.
pub const MAX_ITERATIONS: usize = 20;

/// An iteration that leaves `‖ε‖₂` above this fraction of its value ends the tick's iterations.
const POOR_CONTRACTION: f64 = 0.5;

/// Halvings of a step that does not lower `‖ε‖₂` before the iteration stops.
const BACKTRACKS: usize = 5;

/// Base damping λ₀² of the least-squares step.
const LAMBDA0_SQ: f64 = 1e-10;

/// Damping growth with the residual: `λ² = λ₀² + c ‖ε‖²`.
const DAMPING_GAIN: f64 = 1e-2;

/// The damping gain without a reference solution (a target out of reach): stronger, see the module
/// docs.
const DAMPING_GAIN_UNREACHABLE: f64 = 1.0;

/// How the limited step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// `‖ε‖₂ < ε_lim` at the result.
    pub met: bool,
    /// `‖ε‖₂` at the result.
    pub residual: f64,
    /// Which limits held joints (or scaled the task).
    pub limited: Limited,
    /// Iterations taken.
    pub iterations: usize,
}

/// Workspace of the limited step, allocated once.
#[derive(Debug, Clone)]
pub struct Saturation {
    n: usize,
    m: usize,
    kin: FrameDerivatives,
    eps: [f64; 6],
    /// `D = ∂ε/∂q`, m × n column-major.
    d: Vec<f64>,
    q_ref: Vec<f64>,
    secondary: Vec<f64>,
    dq: Vec<f64>,
    best: Vec<f64>,
    saturated: Vec<bool>,
    at_lo: Vec<bool>,
    /// The bound a saturated joint is held at.
    sat_value: Vec<f64>,
    q_old: Vec<f64>,
    /// The null-space part of the secondary motion of the current step.
    null: Vec<f64>,
    /// Whether the current solve has a reference solution.
    pull: bool,
    /// `D` and the factor of `D Dᵀ + λ₀² I` of [`Saturation::kernel_at`].
    kernel_d: Vec<f64>,
    kernel_factor: [f64; 36],
    kernel_ok: bool,
    kernel_held: Vec<bool>,
    kernel_full: Vec<f64>,
}

impl Saturation {
    /// A workspace for `n` joints and a task of dimension `m`.
    pub fn new(n: usize, m: usize) -> Self {
        Saturation {
            n,
            m,
            kin: FrameDerivatives::new(n),
            eps: [0.0; 6],
            d: vec![0.0; m * n],
            q_ref: vec![0.0; n],
            secondary: vec![0.0; n],
            dq: vec![0.0; n],
            best: vec![0.0; n],
            saturated: vec![false; n],
            at_lo: vec![false; n],
            sat_value: vec![0.0; n],
            q_old: vec![0.0; n],
            null: vec![0.0; n],
            pull: false,
            kernel_d: vec![0.0; m * n],
            kernel_factor: [0.0; 36],
            kernel_ok: false,
            kernel_held: vec![false; n],
            kernel_full: vec![0.0; m * n],
        }
    }

    /// `ε` and `D` at `q`; returns `‖ε‖₂` (NaN when not finite).
    fn evaluate(&mut self, problem: &Problem, target: &Target, q: &[f64]) -> f64 {
        let (n, m) = (self.n, self.m);
        self.kin.compute(&problem.chain, q);
        let tip = self.kin.frames()[n];
        problem.task.residual(target, &tip, &mut self.eps[..m]);
        let mp = m.min(3);
        for j in 0..n {
            let dp = self.kin.dp(n, j);
            for a in 0..mp {
                self.d[a + m * j] = -dp[a];
            }
            if problem.task == Task::Pose {
                let dr = self.kin.dr(n, j);
                let r: Mat3<Dual64> =
                    std::array::from_fn(|a| std::array::from_fn(|b| Dual64::new(tip.r[a][b], dr[a][b])));
                let o = orientation_error(&target.rotation, &r);
                for a in 0..3 {
                    self.d[3 + a + m * j] = o[a].eps;
                }
            }
        }
        let r = self.eps[..m].iter().map(|v| v * v).sum::<f64>().sqrt();
        if r.is_finite() && self.d.iter().all(|v| v.is_finite()) { r } else { f64::NAN }
    }

    /// Solves the task within `bx` from `q` (which must lie in `bx`; it is clamped first), pulled
    /// towards `reference` in the null space (`None`: no secondary motion). `q` leaves as the
    /// result, inside `bx`.
    pub fn solve(
        &mut self,
        problem: &Problem,
        target: &Target,
        bx: &TickBox,
        reference: Option<&[f64]>,
        eps_lim: f64,
        q: &mut [f64],
    ) -> Outcome {
        let n = self.n;
        match reference {
            Some(r) => self.q_ref.copy_from_slice(r),
            None => self.q_ref.copy_from_slice(q),
        }
        bx.clamp(q);
        let mut scaled = false;
        self.saturated.fill(false);
        let mut res = self.evaluate(problem, target, q);
        let mut iterations = 0;
        // The first iteration always runs when there is a reference: it carries the null-space motion
        // even when q already meets the task.
        let pull = reference.is_some();
        self.pull = pull;
        while res.is_finite() && (res >= eps_lim || (pull && iterations == 0)) && iterations < MAX_ITERATIONS
        {
            iterations += 1;
            // The secondary motion is taken in the first iteration only: moving along the null space
            // at every iteration would add a second-order task error each time (of the order of
            // |d|² times the curvature), and the later iterations would not converge below it.
            for i in 0..n {
                self.secondary[i] =
                    if iterations == 1 { self.q_ref[i].max(bx.lo[i]).min(bx.hi[i]) - q[i] } else { 0.0 };
            }
            // Saturation loop: at most n joints join S.
            self.saturated.fill(false);
            let mut best_alpha = -1.0;
            let mut fitted = false;
            for _ in 0..=n {
                if !self.step_with_saturation(q, res) {
                    break;
                }
                // The task part decides the saturations; the secondary motion is then scaled to fit.
                let (alpha, worst) = self.fitting_fraction(q, bx);
                if alpha >= 1.0 {
                    fitted = true;
                    let beta = self.null_fraction(q, bx);
                    for i in 0..n {
                        self.best[i] = self.dq[i] + beta * self.null[i];
                    }
                    best_alpha = 1.0;
                    break;
                }
                if alpha > best_alpha {
                    best_alpha = alpha;
                    for i in 0..n {
                        self.best[i] = alpha * self.dq[i];
                    }
                }
                let Some((j, lo)) = worst else { break };
                self.saturated[j] = true;
                self.at_lo[j] = lo;
                self.sat_value[j] = if lo { bx.lo[j] } else { bx.hi[j] };
            }
            if best_alpha <= 0.0 {
                break;
            }
            if !fitted {
                scaled = true;
            }
            // Backtracking: a step must lower ‖ε‖₂ (or reach ε_lim); Gauss–Newton on a large residual
            // (a target out of reach, the arm stretched) would otherwise overshoot and chatter.
            self.q_old.copy_from_slice(q);
            let before = res;
            let mut scale = 1.0;
            let mut accepted = false;
            for _ in 0..=BACKTRACKS {
                for i in 0..n {
                    q[i] = self.q_old[i] + scale * self.best[i];
                }
                bx.clamp(q);
                res = self.evaluate(problem, target, q);
                if res < before
                    || res < eps_lim
                    || (pull && iterations == 1 && res < 2.0 * before.max(eps_lim))
                {
                    accepted = true;
                    break;
                }
                scale *= 0.5;
            }
            if !accepted {
                q.copy_from_slice(&self.q_old);
                res = before;
                break;
            }
            let step2 = scale * scale * self.best.iter().map(|v| v * v).sum::<f64>();
            // Gauss–Newton on a well-posed free set contracts fast; a poor contraction means the
            // free joints cannot do the task this tick (too few of them, or at a singularity).
            // (Not after the first iteration of a pull: the null-space move may raise ‖ε‖ slightly.)
            if res > POOR_CONTRACTION * before && !(pull && iterations == 1) {
                break;
            }
            // A scaled step ends at the box in the direction the task needs: further iterations
            // would gain little this tick (the tip lags, and catches up on the next ones).
            if !fitted || step2.sqrt() <= 1e-15 * (1.0 + q.iter().map(|v| v * v).sum::<f64>().sqrt()) {
                break;
            }
        }
        // The limits that hold the result: the sides of the box its joints end on.
        let limited = Limited { scaled, ..sides(bx, q) };
        Outcome { met: res < eps_lim, residual: res, limited, iterations }
    }

    /// Prepares [`Saturation::project`] at `q`: the task Jacobian `D` there and the factor of
    /// `D Dᵀ + λ₀² I`. Returns `false` (and projections leave vectors unchanged) when it cannot be
    /// factored or is not finite.
    pub fn kernel_at(&mut self, problem: &Problem, target: &Target, q: &[f64]) -> bool {
        self.kernel_ok = false;
        if !self.evaluate(problem, target, q).is_finite() {
            return false;
        }
        self.kernel_d.copy_from_slice(&self.d);
        self.kernel_full.copy_from_slice(&self.d);
        self.kernel_held.fill(false);
        self.factor_kernel()
    }

    /// `ε` at `q` into `eps` (the first m entries); `false` when it is not finite.
    pub fn residual_at(&mut self, problem: &Problem, target: &Target, q: &[f64], eps: &mut [f64; 6]) -> bool {
        let ok = self.evaluate(problem, target, q).is_finite();
        *eps = self.eps;
        ok
    }

    /// `ε` for `target` at the configuration of the last [`Saturation::residual_at`] (its forward
    /// kinematics reused) into `eps`; `false` when it is not finite.
    pub fn residual_again(&self, problem: &Problem, target: &Target, eps: &mut [f64; 6]) -> bool {
        let m = self.m;
        let tip = self.kin.frames()[self.n];
        problem.task.residual(target, &tip, &mut eps[..m]);
        eps[..m].iter().all(|e| e.is_finite())
    }

    /// `out ← −D_Wᵀ (D_W D_Wᵀ)⁻¹ eps`: the least-norm joint step that removes the task residual
    /// `eps` to first order, with the projector's Jacobian (held joints left out); `false` (out = 0)
    /// without one.
    pub fn least_norm_step(&self, eps: &[f64; 6], out: &mut [f64]) -> bool {
        out.fill(0.0);
        if !self.kernel_ok {
            return false;
        }
        let (n, m) = (self.n, self.m);
        let mut y = *eps;
        cholesky_apply(&self.kernel_factor, m, &mut y);
        for (j, o) in out.iter_mut().enumerate().take(n) {
            *o = -(0..m).map(|r| self.kernel_d[r + m * j] * y[r]).sum::<f64>();
        }
        true
    }

    /// [`Saturation::kernel_at`]'s projection again, with the joints of `held` held (their columns
    /// of `D` zeroed: projections then vanish on them and move the others along ker D_W).
    pub fn hold_in_kernel(&mut self, held: &[bool]) -> bool {
        let (n, m) = (self.n, self.m);
        self.kernel_held.copy_from_slice(held);
        for j in 0..n {
            for r in 0..m {
                self.kernel_d[r + m * j] = if held[j] { 0.0 } else { self.kernel_full[r + m * j] };
            }
        }
        self.factor_kernel()
    }

    fn factor_kernel(&mut self) -> bool {
        let (n, m) = (self.n, self.m);
        self.kernel_ok = false;
        let mut a = [0.0; 36];
        for r in 0..m {
            for c in 0..m {
                a[r * 6 + c] =
                    (0..n).map(|j| self.kernel_d[r + m * j] * self.kernel_d[c + m * j]).sum::<f64>();
            }
            a[r * 6 + r] += LAMBDA0_SQ;
        }
        self.kernel_ok = cholesky_factor(&mut a, m);
        self.kernel_factor = a;
        self.kernel_ok
    }

    /// `v ← (I − Dᵀ (D Dᵀ)⁻¹ D) v`: the projection onto ker D at the configuration of the last
    /// [`Saturation::kernel_at`]; `false` (v unchanged) without one.
    pub fn project(&self, v: &mut [f64]) -> bool {
        if !self.kernel_ok {
            return false;
        }
        let (n, m) = (self.n, self.m);
        let d = &self.kernel_d;
        for (vj, h) in v.iter_mut().zip(&self.kernel_held) {
            if *h {
                *vj = 0.0;
            }
        }
        let mut y = [0.0; 6];
        for (r, yr) in y.iter_mut().enumerate().take(m) {
            *yr = (0..n).map(|j| d[r + m * j] * v[j]).sum::<f64>();
        }
        cholesky_apply(&self.kernel_factor, m, &mut y);
        for (j, vj) in v.iter_mut().enumerate() {
            *vj -= (0..m).map(|r| d[r + m * j] * y[r]).sum::<f64>();
        }
        true
    }

    /// The step of the current saturated set into `self.dq` (see the module docs); `false` when the
    /// damped system cannot be solved.
    fn step_with_saturation(&mut self, q: &[f64], res: f64) -> bool {
        let (n, m) = (self.n, self.m);
        // Task part: rhs = −ε − D δ_S (δ_S to the bound for saturated joints); null-space part of
        // the secondary motion: rhs₂ = D_W d (d on the free joints).
        let mut rhs = [0.0; 6];
        let mut rhs2 = [0.0; 6];
        for a in 0..m {
            rhs[a] = -self.eps[a];
        }
        for i in 0..n {
            if self.saturated[i] {
                let delta = self.sat_value[i] - q[i];
                self.dq[i] = delta;
                self.null[i] = 0.0;
                for a in 0..m {
                    rhs[a] -= self.d[a + m * i] * delta;
                }
            } else {
                self.dq[i] = 0.0;
                self.null[i] = self.secondary[i];
                for a in 0..m {
                    rhs2[a] += self.d[a + m * i] * self.secondary[i];
                }
            }
        }
        // A = D_W D_Wᵀ + λ² I (m × m, row-major in a fixed array).
        let gain = if self.pull { DAMPING_GAIN } else { DAMPING_GAIN_UNREACHABLE };
        let lambda2 = LAMBDA0_SQ + gain * res * res;
        let mut a_mat = [0.0; 36];
        for r in 0..m {
            for c in 0..=r {
                let mut s = 0.0;
                for i in 0..n {
                    if !self.saturated[i] {
                        s += self.d[r + m * i] * self.d[c + m * i];
                    }
                }
                a_mat[r * 6 + c] = s;
                a_mat[c * 6 + r] = s;
            }
            a_mat[r * 6 + r] += lambda2;
        }
        if !cholesky_factor(&mut a_mat, m) {
            return false;
        }
        cholesky_apply(&a_mat, m, &mut rhs);
        cholesky_apply(&a_mat, m, &mut rhs2);
        for i in 0..n {
            if !self.saturated[i] {
                let (mut s, mut s2) = (0.0, 0.0);
                for a in 0..m {
                    s += self.d[a + m * i] * rhs[a];
                    s2 += self.d[a + m * i] * rhs2[a];
                }
                self.dq[i] += s;
                self.null[i] -= s2;
            }
        }
        self.dq.iter().chain(&self.null).all(|v| v.is_finite())
    }

    /// The largest `β ∈ [0, 1]` with `lo ≤ q + Δq_task + β Δq_null ≤ hi` (given that the task part
    /// fits): how much of the secondary motion this step can carry.
    fn null_fraction(&self, q: &[f64], bx: &TickBox) -> f64 {
        let mut beta = 1.0f64;
        for i in 0..self.n {
            let x = q[i] + self.dq[i];
            let b = self.null[i];
            if b > 0.0 && x + b > bx.hi[i] {
                beta = beta.min(((bx.hi[i] - x) / b).max(0.0));
            } else if b < 0.0 && x + b < bx.lo[i] {
                beta = beta.min(((bx.lo[i] - x) / b).max(0.0));
            }
        }
        beta
    }

    /// The largest `α ∈ [0, 1]` with `lo ≤ q + α Δq ≤ hi` for the free joints, and the free joint
    /// that limits it (with `true` for its lower side).
    fn fitting_fraction(&self, q: &[f64], bx: &TickBox) -> (f64, Option<(usize, bool)>) {
        let mut alpha = 1.0;
        let mut worst = None;
        for i in 0..self.n {
            if self.saturated[i] {
                continue;
            }
            let d = self.dq[i];
            let target = q[i] + d;
            let (limit, lo) = if target > bx.hi[i] {
                (bx.hi[i], false)
            } else if target < bx.lo[i] {
                (bx.lo[i], true)
            } else {
                continue;
            };
            let a = ((limit - q[i]) / d).clamp(0.0, 1.0);
            if worst.is_none() || a < alpha {
                alpha = a;
                worst = Some((i, lo));
            }
        }
        (alpha, worst)
    }
}

/// Cholesky factor `A = L Lᵀ` in place (lower triangle, row stride 6) of a symmetric positive
/// definite m × m matrix; `false` when it is not positive definite.
pub(crate) fn cholesky_factor(a: &mut [f64; 36], m: usize) -> bool {
    for j in 0..m {
        let mut s = a[j * 6 + j];
        for k in 0..j {
            s -= a[j * 6 + k] * a[j * 6 + k];
        }
        if !(s > 0.0 && s.is_finite()) {
            return false;
        }
        let l = s.sqrt();
        a[j * 6 + j] = l;
        for i in j + 1..m {
            let mut s = a[i * 6 + j];
            for k in 0..j {
                s -= a[i * 6 + k] * a[j * 6 + k];
            }
            a[i * 6 + j] = s / l;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place with the factor of [`cholesky_factor`].
pub(crate) fn cholesky_apply(a: &[f64; 36], m: usize, b: &mut [f64; 6]) {
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * 6 + k] * b[k];
        }
        b[i] = s / a[i * 6 + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k * 6 + i] * b[k];
        }
        b[i] = s / a[i * 6 + i];
    }
}
