//! Exact first and second partial derivatives of the joint frames with respect to `q`, by the chain
//! rule through the kinematics (the fast alternative to nested dual numbers).
//!
//! With the frames of [`crate::kinematics::forward`] at `q` (base frame), joint `j` has the base-frame unit axis
//! `w_j = R_j a_j` (`R_j` the joint's frame rotation; for a revolute joint `Rot(a_j, q_j) a_j = a_j`) and
//! the point `o_j = p_j` on its axis. Joint `j` moves frames `f ≥ j` (frame `n` is the tip) rigidly:
//!
//! ```text
//! ∂p_f/∂q_j = w_j × (p_f − o_j)   (revolute)      ∂p_f/∂q_j = w_j   (prismatic)      (j ≤ f; 0 otherwise)
//! ∂R_f/∂q_j = [w_j]× R_f          (revolute)      ∂R_f/∂q_j = 0     (prismatic)
//! ```
//!
//! Joint `i ≤ j` moves the axis of joint `j` and the frame together, so a free vector `v` carried by the
//! subchain obeys `∂v/∂q_i = w_i × v` (revolute `i`; prismatic `i` translates and leaves it unchanged).
//! Hence, for `i ≤ j ≤ f` (symmetric in `i, j`; zero when `max(i, j) > f`):
//!
//! ```text
//! ∂²p_f/∂q_i∂q_j = w_i × ∂p_f/∂q_j                       (revolute i; 0 for prismatic i)
//! ∂²R_f/∂q_i∂q_j = [w_i]× [w_j]× R_f                      (both revolute; 0 otherwise)
//! ```
//!
//! (for `i = j` revolute this is `[w_j]×² R_f`; for `i < j` it follows from `∂w_j/∂q_i = w_i × w_j` and
//! `[a × b]× = [a]×[b]× − [b]×[a]×`.)
//!
//! A point on link `k`, `x = (1 − λ) p_k + λ p_{k+1}`, has the Jacobian columns
//! `J_x,j = (1 − λ) ∂p_k/∂q_j + λ ∂p_{k+1}/∂q_j`, and for `i ≤ j` the curvature
//! `∂²x/∂q_i∂q_j = w_i × J_x,j` (revolute `i`). A function `φ(X)` of stacked link points `X` therefore has
//!
//! ```text
//! ∇_q φ  = J_Xᵀ ∇_X φ
//! ∇²_q φ = J_Xᵀ ∇²_X φ J_X + Σ_points  [ (g_x × w_i) · J_x,j ]_{i ≤ j, symmetrised}     (g_x = ∂φ/∂x)
//! ```
//!
//! which [`Accumulator::add_points`] gathers per frame origin and evaluates once per evaluation
//! (`O(n²)` per frame, whatever the number of terms); the small derivatives `∇_X φ`,
//! `∇²_X φ` come from automatic differentiation over the few point coordinates. Everything here is
//! `f64`; the whole set is computed once per evaluation in `O(n²)`.

use crate::kinematics::forward::{Frame, forward_with_trig};
use crate::model::chain::Chain;
use crate::scalar::{Dual64, HyperDual64, Mat3, Vec3, cross};

/// The frames at `q` and their exact partial derivatives (see the module docs).
#[derive(Debug, Clone)]
pub struct FrameDerivatives {
    n: usize,
    frames: Vec<Frame<f64>>,
    axes: Vec<Vec3<f64>>,
    revolute: Vec<bool>,
    /// `∂p_f/∂q_j` at `[f · n + j]`, `f = 0 … n`.
    jp: Vec<Vec3<f64>>,
    /// Per joint: the base angle `q̄_j` with its exact `(sin, cos)` from libm (`trig_base`), and
    /// the `(sin, cos)` of the last `compute` (`trig`); see [`TRIG_STEP`].
    trig_q: Vec<f64>,
    trig_base: Vec<(f64, f64)>,
    trig: Vec<(f64, f64)>,
}

/// Joint angles within this distance \[rad\] of the joint's base angle `q̄` get their sine and cosine
/// by angle addition from the exact values at `q̄` and a Taylor series of the difference `d`
/// (`sin d = d − d³/3! + … + d⁹/9!`, `cos d = 1 − d²/2! + … + d¹⁰/10!`; truncation below
/// `0.1¹¹/11! ≈ 3e-19`), a few ulp from libm's `sin_cos(q)` and without its cost; farther away the
/// base moves to `q` (one libm call). The bases never chain, so the error does not accumulate
/// (checked against libm in `tests/robots_builtin.rs`).
pub const TRIG_STEP: f64 = 0.1;

/// `(sin d, cos d)` for `|d| ≤ TRIG_STEP` (Horner form of the Taylor series in `d²`).
#[inline(always)]
fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    // Coefficients 1/k! in ascending powers (products, not divisions: no long dependency chain).
    const S: [f64; 5] = [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
    const C: [f64; 6] = [1.0, -0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0, -1.0 / 3_628_800.0];
    let s = d * (S[0] + d2 * (S[1] + d2 * (S[2] + d2 * (S[3] + d2 * S[4]))));
    let c = C[0] + d2 * (C[1] + d2 * (C[2] + d2 * (C[3] + d2 * (C[4] + d2 * C[5]))));
    (s, c)
}

impl FrameDerivatives {
    /// Buffers for a chain of `n` joints.
    pub fn new(n: usize) -> Self {
        FrameDerivatives {
            n,
            frames: vec![Frame::default(); n + 1],
            axes: vec![[0.0; 3]; n],
            revolute: vec![true; n],
            jp: vec![[0.0; 3]; (n + 1) * n],
            trig_q: vec![0.0; n],
            trig_base: vec![(0.0, 1.0); n],
            trig: vec![(0.0, 1.0); n],
        }
    }

    /// Computes the frames and first partials at `q` (`q.len() == chain.dof()`, sizes as in [`Self::new`]).
    pub fn compute(&mut self, chain: &Chain, q: &[f64]) {
        let n = self.n;
        for j in 0..n {
            let d = q[j] - self.trig_q[j];
            // (The initial base q̄ = 0 with (0, 1) is exact; a NaN difference takes the libm branch.)
            self.trig[j] = if d.abs() <= TRIG_STEP {
                let (sb, cb) = self.trig_base[j];
                let (sd, cd) = small_sin_cos(d);
                (sb * cd + cb * sd, cb * cd - sb * sd)
            } else {
                let sc = q[j].sin_cos();
                self.trig_q[j] = q[j];
                self.trig_base[j] = sc;
                sc
            };
        }
        let trig = &self.trig;
        forward_with_trig(chain, q, |k| trig[k], &mut self.frames);
        // Column j of jp: ∂p_f/∂q_j = w_j × (p_f − o_j) (revolute) or w_j (prismatic) for f ≥ j;
        // the entries f < j are zero and never written (set in `new`).
        for (j, seg) in chain.segments().iter().enumerate() {
            let r = &self.frames[j].r;
            let a = seg.axis;
            let w: Vec3<f64> = std::array::from_fn(|i| r[i][0] * a[0] + r[i][1] * a[1] + r[i][2] * a[2]);
            self.axes[j] = w;
            self.revolute[j] = !seg.prismatic;
            let o = self.frames[j].p;
            for (f, frame) in self.frames.iter().enumerate().skip(j) {
                let pf = frame.p;
                self.jp[f * n + j] =
                    if seg.prismatic { w } else { cross(&w, &[pf[0] - o[0], pf[1] - o[1], pf[2] - o[2]]) };
            }
        }
    }

    /// The number of joints `n`.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The frames at `q` (`n + 1`, the tip last).
    pub fn frames(&self) -> &[Frame<f64>] {
        &self.frames
    }

    /// The base-frame unit axis `w_j` of joint `j`.
    pub fn axis(&self, j: usize) -> Vec3<f64> {
        self.axes[j]
    }

    /// Whether joint `j` rotates.
    pub fn is_revolute(&self, j: usize) -> bool {
        self.revolute[j]
    }

    /// `∂p_f/∂q_j`.
    #[inline]
    pub fn dp(&self, f: usize, j: usize) -> Vec3<f64> {
        self.jp[f * self.n + j]
    }

    /// `∂²p_f/∂q_i∂q_j`.
    #[inline]
    pub fn d2p(&self, f: usize, i: usize, j: usize) -> Vec3<f64> {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        if b > f || !self.revolute[a] { [0.0; 3] } else { cross(&self.axes[a], &self.dp(f, b)) }
    }

    /// `∂R_f/∂q_j`.
    #[inline]
    pub fn dr(&self, f: usize, j: usize) -> Mat3<f64> {
        if j > f || !self.revolute[j] {
            return [[0.0; 3]; 3];
        }
        skew_mul(&self.axes[j], &self.frames[f].r)
    }

    /// `∂²R_f/∂q_i∂q_j`.
    #[inline]
    pub fn d2r(&self, f: usize, i: usize, j: usize) -> Mat3<f64> {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        if b > f || !self.revolute[a] || !self.revolute[b] {
            return [[0.0; 3]; 3];
        }
        skew_mul(&self.axes[a], &skew_mul(&self.axes[b], &self.frames[f].r))
    }

    /// The number of leading joints that move the point at fraction `lambda` of link `k`.
    #[inline]
    fn support(&self, k: usize, lambda: f64) -> usize {
        if lambda == 0.0 { (k + 1).min(self.n) } else { (k + 2).min(self.n) }
    }

    /// `J_x,j` of the point at fraction `lambda` of link `k`.
    #[inline]
    pub fn point_dp(&self, k: usize, lambda: f64, j: usize) -> Vec3<f64> {
        let a = self.dp(k, j);
        if lambda == 0.0 {
            return a;
        }
        let b = self.dp(k + 1, j);
        let l = lambda;
        [a[0] + l * (b[0] - a[0]), a[1] + l * (b[1] - a[1]), a[2] + l * (b[2] - a[2])]
    }

    /// `J_x,j` of the point `x` (base frame, \[m\]) rigidly attached to frame `f`: `w_j × (x − o_j)`
    /// (revolute `j`) or `w_j` (prismatic `j`) for `j ≤ f`, zero for `j > f`.
    #[inline]
    pub fn attached_dp(&self, f: usize, x: &Vec3<f64>, j: usize) -> Vec3<f64> {
        if j > f {
            return [0.0; 3];
        }
        let w = self.axes[j];
        if !self.revolute[j] {
            return w;
        }
        let o = self.frames[j].p;
        cross(&w, &[x[0] - o[0], x[1] - o[1], x[2] - o[2]])
    }

    /// `J_x,j` of an anchored point (see [`PointRef`]).
    #[inline]
    pub fn point_ref_dp(&self, p: &PointRef, j: usize) -> Vec3<f64> {
        match *p {
            PointRef::Origin(f) => {
                if j < self.support(f, 0.0) {
                    self.dp(f, j)
                } else {
                    [0.0; 3]
                }
            }
            PointRef::Attached { frame, x } => self.attached_dp(frame, &x, j),
            PointRef::Fixed => [0.0; 3],
        }
    }

    /// The number of leading joints that move an anchored point.
    #[inline]
    fn point_ref_support(&self, p: &PointRef) -> usize {
        match *p {
            PointRef::Origin(f) => self.support(f, 0.0),
            PointRef::Attached { frame, .. } => (frame + 1).min(self.n),
            PointRef::Fixed => 0,
        }
    }

    /// Frame `f` on first-order duals along joint `j`.
    pub fn dual_frame(&self, f: usize, j: usize) -> Frame<Dual64> {
        let fr = &self.frames[f];
        let dp = self.dp(f, j);
        let dr = self.dr(f, j);
        Frame {
            r: std::array::from_fn(|a| std::array::from_fn(|b| Dual64::new(fr.r[a][b], dr[a][b]))),
            p: std::array::from_fn(|a| Dual64::new(fr.p[a], dp[a])),
        }
    }

    /// Frame `f` on hyper-duals along joints `i` (ε₁) and `k` (ε₂).
    pub fn hyper_frame(&self, f: usize, i: usize, k: usize) -> Frame<HyperDual64> {
        let fr = &self.frames[f];
        let (pi, pk, pik) = (self.dp(f, i), self.dp(f, k), self.d2p(f, i, k));
        let (ri, rk, rik) = (self.dr(f, i), self.dr(f, k), self.d2r(f, i, k));
        Frame {
            r: std::array::from_fn(|a| {
                std::array::from_fn(|b| HyperDual64::new(fr.r[a][b], ri[a][b], rk[a][b], rik[a][b]))
            }),
            p: std::array::from_fn(|a| HyperDual64::new(fr.p[a], pi[a], pk[a], pik[a])),
        }
    }
}

/// `[w]× M`: the cross product of `w` with every column of `M`.
#[inline]
fn skew_mul(w: &Vec3<f64>, m: &Mat3<f64>) -> Mat3<f64> {
    let mut out = [[0.0; 3]; 3];
    for c in 0..3 {
        let col = [m[0][c], m[1][c], m[2][c]];
        let x = cross(w, &col);
        for r in 0..3 {
            out[r][c] = x[r];
        }
    }
    out
}

/// A point of the arm and how it moves with `q`, for [`Accumulator::add_anchored`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointRef {
    /// The origin `p_f` of frame `f` (`J = ∂p_f/∂q`).
    Origin(usize),
    /// The point `x` (base frame, \[m\], at the current `q`) rigidly attached to frame `f`
    /// (`J_j = w_j × (x − o_j)`, `j ≤ f`).
    Attached {
        /// The frame it moves with.
        frame: usize,
        /// Its position now.
        x: Vec3<f64>,
    },
    /// A point that no joint moves (on the base).
    Fixed,
}

/// Largest number of link points a single [`Accumulator::add_points`] call takes.
pub const MAX_POINTS: usize = 4;

/// Where fast objective terms add their weighted value, gradient and Hessian.
///
/// The Hessian, when requested, is accumulated in its **upper triangle** (`i ≤ j`, column-major
/// `hess[i + n·j]`); the caller mirrors it. `scratch` holds `3 · MAX_POINTS · n` numbers.
///
/// Point contributions ([`Accumulator::add_points`]) are gathered per frame origin: a point
/// `x = (1 − λ) p_k + λ p_{k+1}` has weights `c_k = 1 − λ`, `c_{k+1} = λ`, so
/// `G_f = Σ weight · c_f g` and, with the Hessian, the 3 × 3 blocks `B_ff`, `B_f,f+1` of
/// `Σ weight · c_f c_f' h` over the frame origins. They reach `grad` as `Σ_f J_{p_f}ᵀ G_f` and `hess`
/// as `Σ J_{p_f}ᵀ B_ff' J_{p_f'} + Σ_f [(G_f × w_i) · J_{p_f,j}]` in
/// [`crate::inverse::objective::Objective::accumulate`]: `O(1)` per constraint instead of `O(n)` / `O(n²)`.
/// Calls whose points span non-adjacent frames are added directly.
#[derive(Debug)]
pub struct Accumulator<'a> {
    /// `Σ wᵢ φᵢ` so far.
    pub value: f64,
    /// `Σ wᵢ ∇φᵢ` so far (length n), without the gathered point contributions until they are flushed.
    pub grad: &'a mut [f64],
    /// `Σ wᵢ ∇²φᵢ` so far, upper triangle, or empty when only first order is wanted.
    pub hess: &'a mut [f64],
    pub(crate) scratch: &'a mut [f64],
    /// `G_f` for the frame origins `f = 0 … n` at `[3f ..]`, zero when nothing is pending.
    pub(crate) frame_grad: &'a mut [f64],
    /// The frame-origin Hessian blocks `B_ff`, `B_f,f+1` (row-major 3×3 each) at `[18f ..]`, when
    /// the Hessian is wanted (else empty); zero when nothing is pending.
    pub(crate) frame_hess: &'a mut [f64],
    /// Whether `frame_grad` / `frame_hess` hold contributions not yet in `grad` / `hess`.
    pub(crate) pending: bool,
}

impl Accumulator<'_> {
    /// Whether the Hessian is wanted.
    #[inline]
    pub fn wants_hessian(&self) -> bool {
        !self.hess.is_empty()
    }

    /// Adds `weight · ∂φ/∂qᵢ` to the gradient and `weight · ∂²φ/∂qᵢ²` to the Hessian's diagonal
    /// for a term that is a sum of functions of single joints.
    #[inline]
    pub fn add_joint(&mut self, i: usize, weight: f64, d1: f64, d2: f64) {
        self.grad[i] += weight * d1;
        if !self.hess.is_empty() {
            let n = self.grad.len();
            self.hess[i + n * i] += weight * d2;
        }
    }

    /// Adds the gathered point contributions (`Σ_f J_{p_f}ᵀ G_f` to `grad`, and with the Hessian the
    /// frame blocks and the curvature terms to `hess`, see [`Accumulator::add_points`]) and clears
    /// them; called once at the end of an objective's accumulation.
    pub(crate) fn flush_points(&mut self, kin: &FrameDerivatives) {
        if !self.pending {
            return;
        }
        let n = kin.n;
        let hessian = !self.hess.is_empty();
        for f in 0..=n {
            let sup = kin.support(f, 0.0);
            let gf = [self.frame_grad[3 * f], self.frame_grad[3 * f + 1], self.frame_grad[3 * f + 2]];
            if gf != [0.0; 3] {
                for j in 0..sup {
                    let d = kin.dp(f, j);
                    self.grad[j] += d[0] * gf[0] + d[1] * gf[1] + d[2] * gf[2];
                    if hessian {
                        // Curvature: (G_f × w_i) · J_{f,j}, i ≤ j revolute.
                        for i in 0..=j {
                            if kin.revolute[i] {
                                let c = cross(&gf, &kin.axes[i]);
                                self.hess[i + n * j] += c[0] * d[0] + c[1] * d[1] + c[2] * d[2];
                            }
                        }
                    }
                }
                self.frame_grad[3 * f..3 * f + 3].fill(0.0);
            }
            if !hessian {
                continue;
            }
            let blocks = &mut self.frame_hess[18 * f..18 * f + 18];
            let (bff, bnext) = blocks.split_at_mut(9);
            let u = &mut self.scratch[..3 * n];
            if bff.iter().any(|&v| v != 0.0) {
                // J_{f,i}ᵀ B_ff J_{f,j}
                for j in 0..sup {
                    let d = kin.dp(f, j);
                    for a in 0..3 {
                        u[3 * j + a] = bff[3 * a] * d[0] + bff[3 * a + 1] * d[1] + bff[3 * a + 2] * d[2];
                    }
                    for i in 0..=j {
                        let e = kin.dp(f, i);
                        self.hess[i + n * j] += e[0] * u[3 * j] + e[1] * u[3 * j + 1] + e[2] * u[3 * j + 2];
                    }
                }
                bff.fill(0.0);
            }
            if f < n && bnext.iter().any(|&v| v != 0.0) {
                // J_{f,i}ᵀ B J_{f+1,j} + J_{f+1,i}ᵀ Bᵀ J_{f,j}, with u_j = B J_{f+1,j}.
                let sup1 = kin.support(f + 1, 0.0);
                for j in 0..sup1 {
                    let d = kin.dp(f + 1, j);
                    for a in 0..3 {
                        u[3 * j + a] =
                            bnext[3 * a] * d[0] + bnext[3 * a + 1] * d[1] + bnext[3 * a + 2] * d[2];
                    }
                }
                for j in 0..sup1 {
                    let dj = kin.dp(f, j);
                    for i in 0..=j {
                        let di = kin.dp(f, i);
                        let t1 = di[0] * u[3 * j] + di[1] * u[3 * j + 1] + di[2] * u[3 * j + 2];
                        let t2 = u[3 * i] * dj[0] + u[3 * i + 1] * dj[1] + u[3 * i + 2] * dj[2];
                        self.hess[i + n * j] += t1 + t2;
                    }
                }
                bnext.fill(0.0);
            }
        }
        self.pending = false;
    }

    /// Adds the chain rule through link points: `X` stacks `P = points.len() ≤ MAX_POINTS` link points
    /// `(k, λ)` (`N = 3P` coordinates), `g = ∂φ/∂X`, `h = ∂²φ/∂X²` (row-major `N × N`, read only when the
    /// Hessian is wanted); adds `weight · J_Xᵀ g` and `weight · (J_Xᵀ h J_X + Σ g_x · ∂²x/∂q²)`.
    pub fn add_points(
        &mut self,
        kin: &FrameDerivatives,
        points: &[(usize, f64)],
        g: &[f64],
        h: &[f64],
        weight: f64,
    ) {
        let np = points.len().min(MAX_POINTS);
        let dim = 3 * np;
        debug_assert!(g.len() >= dim);
        let lim = points[..np].iter().map(|&(k, l)| kin.support(k, l)).max().unwrap_or(0);
        // The frames the points interpolate: gathered per frame (origin) when they span at most
        // two adjacent frames (every built-in constraint), else added directly below.
        let frames_of = |&(k, l): &(usize, f64)| [(k, 1.0 - l), (k + 1, l)];
        let (mut fmin, mut fmax) = (usize::MAX, 0);
        for pt in &points[..np] {
            for (f, cf) in frames_of(pt) {
                if cf != 0.0 {
                    fmin = fmin.min(f);
                    fmax = fmax.max(f);
                }
            }
        }
        let adjacent = fmax <= fmin + 1;
        if self.hess.is_empty() || adjacent {
            // Gathered per frame origin, flushed by `flush_points`.
            if !self.hess.is_empty() {
                for (p, pp) in points[..np].iter().enumerate() {
                    for (p2, pp2) in points[..np].iter().enumerate() {
                        for (f, cf) in frames_of(pp) {
                            for (f2, cf2) in frames_of(pp2) {
                                if cf == 0.0 || cf2 == 0.0 || f2 < f {
                                    continue;
                                }
                                // Block (f, f) or (f, f + 1) of the frame-origin Hessian.
                                let s = weight * cf * cf2;
                                let off = 18 * f + if f2 == f { 0 } else { 9 };
                                for a in 0..3 {
                                    for b in 0..3 {
                                        self.frame_hess[off + 3 * a + b] +=
                                            s * h[(3 * p + a) * dim + 3 * p2 + b];
                                    }
                                }
                            }
                        }
                    }
                }
            }
            for (p, &(k, l)) in points[..np].iter().enumerate() {
                let gp = &g[3 * p..3 * p + 3];
                for (f, cf) in [(k, 1.0 - l), (k + 1, l)] {
                    if cf != 0.0 {
                        let s = weight * cf;
                        let dst = &mut self.frame_grad[3 * f..3 * f + 3];
                        for (d, v) in dst.iter_mut().zip(gp) {
                            *d += s * v;
                        }
                    }
                }
            }
            self.pending = true;
            return;
        }
        // A = J_X, dim × lim, column-major at [r + dim·j].
        let a = &mut self.scratch[..dim * lim.max(1)];
        for (p, &(k, l)) in points[..np].iter().enumerate() {
            for j in 0..lim {
                let d = kin.point_dp(k, l, j);
                a[3 * p + dim * j..3 * p + dim * j + 3].copy_from_slice(&d);
            }
        }
        self.add_jacobian_product(kin, np, lim, g, h, weight);
    }

    /// The chain rule through anchored points ([`PointRef`]), added directly (not gathered):
    /// `X` stacks `P = points.len() ≤ MAX_POINTS` points (`N = 3P` coordinates), `g = ∂φ/∂X`,
    /// `h = ∂²φ/∂X²` (row-major `N × N`, read only when the Hessian is wanted); adds `weight · J_Xᵀ g`
    /// and `weight · (J_Xᵀ h J_X + Σ_x (g_x × w_i) · J_x,j)` (`i ≤ j`, revolute `i`), the curvature
    /// `∂²x/∂q_i∂q_j = w_i × J_x,j` holding for frame origins and attached points alike.
    pub fn add_anchored(
        &mut self,
        kin: &FrameDerivatives,
        points: &[PointRef],
        g: &[f64],
        h: &[f64],
        weight: f64,
    ) {
        let np = points.len().min(MAX_POINTS);
        let dim = 3 * np;
        let lim = points[..np].iter().map(|p| kin.point_ref_support(p)).max().unwrap_or(0);
        if lim == 0 {
            return;
        }
        // A = J_X, dim × lim, column-major at [r + dim·j].
        let a = &mut self.scratch[..dim * lim];
        for (p, pt) in points[..np].iter().enumerate() {
            for j in 0..lim {
                let d = kin.point_ref_dp(pt, j);
                a[3 * p + dim * j..3 * p + dim * j + 3].copy_from_slice(&d);
            }
        }
        self.add_jacobian_product(kin, np, lim, g, h, weight);
    }

    /// With `J_X` (`3·np × lim`, column-major) in `scratch`: adds `weight · J_Xᵀ g` and, when the
    /// Hessian is wanted, `weight · (J_Xᵀ h J_X + Σ_x (g_x × w_i) · J_x,j)` (`i ≤ j`, revolute `i`).
    fn add_jacobian_product(
        &mut self,
        kin: &FrameDerivatives,
        np: usize,
        lim: usize,
        g: &[f64],
        h: &[f64],
        weight: f64,
    ) {
        let n = kin.n;
        let dim = 3 * np;
        let a = &self.scratch[..dim * lim];
        for j in 0..lim {
            let col = &a[dim * j..dim * (j + 1)];
            let s: f64 = col.iter().zip(g).map(|(x, y)| x * y).sum();
            self.grad[j] += weight * s;
        }
        if self.hess.is_empty() {
            return;
        }
        let mut hc = [0.0; 3 * MAX_POINTS];
        for j in 0..lim {
            let col = &a[dim * j..dim * (j + 1)];
            // h · A_j
            for r in 0..dim {
                let row = &h[r * dim..(r + 1) * dim];
                hc[r] = row.iter().zip(col).map(|(x, y)| x * y).sum();
            }
            for i in 0..=j {
                let coli = &a[dim * i..dim * (i + 1)];
                let mut s: f64 = coli.iter().zip(&hc[..dim]).map(|(x, y)| x * y).sum();
                if kin.revolute[i] {
                    let w = kin.axes[i];
                    for p in 0..np {
                        let gp = [g[3 * p], g[3 * p + 1], g[3 * p + 2]];
                        let c = cross(&gp, &w);
                        s += c[0] * col[3 * p] + c[1] * col[3 * p + 1] + c[2] * col[3 * p + 2];
                    }
                }
                self.hess[i + n * j] += weight * s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sums of the contributions of two link points, gathered per frame (one call per point) and
    /// added directly (one call with both points, on non-adjacent links), agree: value-free
    /// gradient and upper-triangle Hessian, on the 7-joint arm at a generic configuration.
    #[test]
    fn gathered_and_direct_point_contributions_agree() {
        let chain = crate::model::robots::arm7();
        let n = chain.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
        let mut kin = FrameDerivatives::new(n);
        kin.compute(&chain, &q);
        let points = [(1usize, 0.3), (4usize, 0.8)];
        let g = [0.4, -1.1, 0.7, 0.2, 0.9, -0.5];
        // Symmetric 6 × 6 with coupling between the two points.
        let mut h = [0.0; 36];
        for a in 0..6 {
            for b in 0..6 {
                h[a * 6 + b] = 0.1 * ((a + 1) * (b + 1)) as f64 + if a == b { 1.0 } else { 0.0 };
            }
        }
        let run = |split: bool| {
            let (mut grad, mut hess) = (vec![0.0; n], vec![0.0; n * n]);
            let (mut scratch, mut fg, mut fh) =
                (vec![0.0; 3 * MAX_POINTS * n], vec![0.0; 3 * (n + 1)], vec![0.0; 18 * (n + 1)]);
            let mut acc = Accumulator {
                value: 0.0,
                grad: &mut grad,
                hess: &mut hess,
                scratch: &mut scratch,
                frame_grad: &mut fg,
                frame_hess: &mut fh,
                pending: false,
            };
            if split {
                // Block-diagonal part per point (gathered), the cross blocks are not expressible
                // point by point: only compare the block-diagonal Hessian.
                for (p, pt) in points.iter().enumerate() {
                    let hp: Vec<f64> = (0..9).map(|i| h[(3 * p + i / 3) * 6 + 3 * p + i % 3]).collect();
                    acc.add_points(&kin, &[*pt], &g[3 * p..3 * p + 3], &hp, 2.0);
                }
            } else {
                let mut hd = h;
                for a in 0..6 {
                    for b in 0..6 {
                        if a / 3 != b / 3 {
                            hd[a * 6 + b] = 0.0;
                        }
                    }
                }
                acc.add_points(&kin, &points, &g, &hd, 2.0);
            }
            acc.flush_points(&kin);
            (grad, hess)
        };
        let (g1, h1) = run(true);
        let (g2, h2) = run(false);
        for j in 0..n {
            approx::assert_abs_diff_eq!(g1[j], g2[j], epsilon = 1e-12);
            for i in 0..=j {
                approx::assert_abs_diff_eq!(h1[i + n * j], h2[i + n * j], epsilon = 1e-12);
            }
        }
        assert!(g1.iter().any(|v| v.abs() > 1e-3) && h1.iter().any(|v| v.abs() > 1e-3));
    }
}
