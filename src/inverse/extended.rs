//! The extended model of the paper (eqs. 3–5, 33): the square system whose root is the optimal
//! configuration of a path sample.
//!
//! ```text
//! F(q) = [ f(q) ; N(q)ᵀ ∂φₑ/∂q ] ,  X_d = [ x_d ; 0 ] ,  ε = X_d − F(q) ,  J_e = ∂F/∂q   (n × n)
//! ```
//!
//! For pose tasks the top block of `ε` is the task residual `x_d ⊖ f(q)` of [`crate::inverse::task`] and the top
//! block of `J_e` is `−∂ε_x/∂q`. `N(q)` is the smooth projected basis of [`crate::inverse::nullspace`], with the
//! reference basis `N₀` held fixed during a sample.
//!
//! Derivatives are exact, by one of two paths ([`Derivatives`]):
//!
//! **Chain rule (default, [`Extended::first_order`], [`Extended::full`]).** One `f64` forward pass
//! and the exact frame derivatives of [`crate::kinematics::chainrule`] (`O(n²)`): the position rows of
//! `∂ε_x/∂q = −∂p_tip/∂q` and `∂²ε_x/∂qᵢ∂q_k = −∂²p_tip/∂qᵢ∂q_k` in closed form; the orientation rows by
//! evaluating the rotation-vector error once per direction (pair) on dual (hyper-dual) numbers whose
//! parts are `R`, `∂R/∂qᵢ`, `∂R/∂q_k`, `∂²R/∂qᵢ∂q_k`; `φₑ` and its derivatives from the terms' fast
//! paths ([`crate::inverse::objective::Term::derivatives`]), and for terms without one by automatic
//! differentiation on dual frames built from the same exact derivatives (no repeated kinematics).
//!
//! **Automatic differentiation (the reference, [`Extended::first_order_ad`], [`Extended::full_ad`]).**
//! Forward mode over the kernels written once:
//! * first order (`∂ε_x/∂q`, `∇φₑ`): `n` passes on [`Dual64`], seeded along each joint;
//! * `J_e`: `n(n+1)/2` passes on [`HyperDual64`], seeded along joints `i ≤ k`, give `∂²ε_x/∂qᵢ∂q_k`
//!   and `∇²φₑ`; then, for each column `k`, the optimality term is evaluated once more on [`Dual64`]
//!   numbers whose derivative parts are those second derivatives, which yields `∂(Nᵀ∇φₑ)/∂q_k`,
//!   including `∂N/∂q_k`.
//!
//! The optimality rows of `J_e` are, on the chain-rule path, the closed-form derivative of
//! `N₀ᵀ(g − Jᵀ(JJᵀ)⁻¹Jg)` with one `f64` Cholesky factor (see `assemble_closed`); on the automatic
//! path, one dual evaluation of the optimality term per column.
//!
//! All buffers are allocated once in [`Extended::new`]; evaluations allocate nothing.

use nalgebra::DMatrix;

use crate::inverse::nullspace::{
    Gram, MAX_TASK, RankDeficient, carry_with, project_with, reduced_gradient, reduced_gradient_with,
};
use crate::inverse::objective::{EvalScalar, Objective, TermContext};
use crate::inverse::task::{Target, Task, orientation_error};
use crate::kinematics::chainrule::{Accumulator, FrameDerivatives, MAX_POINTS};
use crate::kinematics::forward::{Frame, forward};
use crate::model::chain::Chain;
use crate::scalar::{Dual64, HyperDual64, Mat3};

/// The model a solver works on: the robot, the task and the objective.
#[derive(Debug)]
pub struct Problem {
    /// The robot.
    pub chain: Chain,
    /// The task space.
    pub task: Task,
    /// The objective `φₑ`.
    pub objective: Objective,
}

impl Problem {
    /// The number of joints `n`.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Checks that the task has dimension `m ≤ n` and that every objective term built for a number of
    /// joints ([`crate::inverse::objective::Term::dof`]) was built for `n`.
    pub fn validate(&self) -> crate::Result<()> {
        let (m, n) = (self.task.dim(), self.dof());
        if m > n {
            return Err(crate::Error::parameter(
                "task",
                self.task.name(),
                format!("a task of dimension <= {n} (the robot's degrees of freedom); this one has {m}"),
            ));
        }
        for wt in self.objective.terms() {
            if let Some(got) = wt.term.dof().filter(|&d| d != n) {
                return Err(crate::Error::Dimension {
                    what: "per-joint values (one per degree of freedom of the robot)",
                    expected: n,
                    got,
                }
                .within(format!("objective term '{}'", wt.term.name())));
            }
        }
        Ok(())
    }
}

/// The per-evaluation context that is not the configuration.
#[derive(Debug, Clone, Copy)]
pub struct EvalContext<'a> {
    /// The desired tip pose `x_d`.
    pub target: &'a Target,
    /// The previous sample's solution.
    pub q_prev: &'a [f64],
    /// Sample time \[s\].
    pub t: f64,
}

/// How [`Extended`] differentiates: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Derivatives {
    /// Exact chain rule through the kinematics, terms' fast paths (the default).
    #[default]
    ChainRule,
    /// Forward-mode automatic differentiation of the whole kinematics and objective (the reference).
    Automatic,
}

/// Workspace and results of evaluating `F` and `J_e`.
#[derive(Debug, Clone)]
pub struct Extended {
    n: usize,
    m: usize,
    mode: Derivatives,
    kin: FrameDerivatives,
    /// The chain ([`Chain::id`](crate::model::chain::Chain)) and joint positions `kin` was computed at
    /// (`kin_valid`): repeated evaluations at the same `q` (the value check, then `J_e`; the last
    /// iterate of a sample and the first of the next) share one forward pass.
    kin_q: Vec<f64>,
    kin_chain: u64,
    kin_valid: bool,
    acc_scratch: Vec<f64>,
    acc_frames: Vec<f64>,
    acc_frame_hess: Vec<f64>,
    qd: Vec<Dual64>,
    frames_d: Vec<Frame<Dual64>>,
    qh: Vec<HyperDual64>,
    frames_h: Vec<Frame<HyperDual64>>,
    /// `∂ε_x/∂q`, m × n column-major.
    jac: Vec<f64>,
    /// Cholesky factor of `J Jᵀ` for the current `jac`, made on first use after each evaluation
    /// (`None`: not yet; `Some(false)`: rank-deficient).
    gram: Gram<f64>,
    gram_state: Option<bool>,
    /// `∂²ε_x/∂qᵢ∂q_k` at `[(i·n + k)·m + a]`.
    d2: Vec<f64>,
    grad: Vec<f64>,
    hess: Vec<f64>,
    scratch: Vec<f64>,
    jd: Vec<Dual64>,
    gd: Vec<Dual64>,
    zd: Vec<Dual64>,
    z: Vec<f64>,
    v: Vec<f64>,
    /// The extended error `ε = X_d − F(q)` (length n).
    pub residual: Vec<f64>,
    /// The extended Jacobian `J_e = ∂F/∂q` (n × n), valid after [`Extended::full`].
    pub je: DMatrix<f64>,
    /// `φₑ(q)`.
    pub phi: f64,
}

impl Extended {
    /// Buffers for `n` joints and a task of dimension `m ≤ n`.
    pub fn new(n: usize, m: usize) -> Self {
        let r = n - m;
        Extended {
            n,
            m,
            mode: Derivatives::default(),
            kin: FrameDerivatives::new(n),
            kin_q: vec![0.0; n],
            kin_chain: 0,
            kin_valid: false,
            acc_scratch: vec![0.0; 3 * MAX_POINTS * n.max(1)],
            acc_frames: vec![0.0; 3 * (n + 1)],
            acc_frame_hess: vec![0.0; 18 * (n + 1)],
            qd: vec![Dual64::from(0.0); n],
            frames_d: vec![Frame::default(); n + 1],
            qh: vec![HyperDual64::from(0.0); n],
            frames_h: vec![Frame::default(); n + 1],
            jac: vec![0.0; m * n],
            gram: Gram::empty(),
            gram_state: None,
            d2: vec![0.0; n * n * m],
            grad: vec![0.0; n],
            hess: vec![0.0; n * n],
            scratch: vec![0.0; n],
            jd: vec![Dual64::from(0.0); m * n],
            gd: vec![Dual64::from(0.0); n],
            zd: vec![Dual64::from(0.0); r],
            z: vec![0.0; r],
            v: vec![0.0; n],
            residual: vec![0.0; n],
            je: DMatrix::zeros(n, n),
            phi: 0.0,
        }
    }

    /// Chooses how the default entry points [`Extended::first_order`], [`Extended::value`] and
    /// [`Extended::full`] differentiate.
    pub fn set_derivatives(&mut self, mode: Derivatives) {
        self.mode = mode;
    }

    /// Forgets the cached forward pass (evaluations on the same chain at bitwise the same `q` reuse
    /// it; a different chain is recognised by itself), e.g. to time evaluations from scratch.
    pub fn invalidate_kinematics(&mut self) {
        self.kin_valid = false;
    }

    /// The frames of the last chain-rule evaluation when it was on `chain` at exactly `q` (bitwise),
    /// else `None`.
    pub fn frames_at(&self, chain: &Chain, q: &[f64]) -> Option<&[Frame<f64>]> {
        self.kin_cached(chain, q).then(|| self.kin.frames())
    }

    fn kin_cached(&self, chain: &Chain, q: &[f64]) -> bool {
        self.kin_valid && self.kin_chain == chain.id() && self.kin_q == q
    }

    /// How the default entry points differentiate.
    pub fn derivatives(&self) -> Derivatives {
        self.mode
    }

    /// The task Jacobian `∂ε_x/∂q` (m × n, column-major) of the last evaluation.
    pub fn task_jacobian(&self) -> &[f64] {
        &self.jac
    }

    /// The task second derivatives `∂²ε_x/∂qᵢ∂q_k` at `[(i·n + k)·m + a]` of the last
    /// [`Extended::full`] evaluation.
    pub fn task_second_derivatives(&self) -> &[f64] {
        &self.d2
    }

    /// The gradient `∇φₑ` of the last evaluation.
    pub fn gradient(&self) -> &[f64] {
        &self.grad
    }

    /// The Hessian `∇²φₑ` (n × n, column-major) of the last [`Extended::full`] evaluation.
    pub fn hessian(&self) -> &[f64] {
        &self.hess
    }

    /// First-order pass: the task residual `ε_x`, `∂ε_x/∂q`, `φₑ` and `∇φₑ` at `q`, by the path
    /// [`Extended::set_derivatives`] chose. Does not touch `N₀`; follow with [`Extended::finish_value`].
    pub fn first_order(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) {
        match self.mode {
            Derivatives::ChainRule => self.first_order_chain(problem, ctx, q),
            Derivatives::Automatic => self.first_order_ad(problem, ctx, q),
        }
    }

    /// Frames and their derivatives at `q` (chain rule), and the task block of `ε`; returns the tip.
    fn chain_residual(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) -> Frame<f64> {
        let m = self.m;
        if !self.kin_cached(&problem.chain, q) {
            self.kin.compute(&problem.chain, q);
            self.kin_q.copy_from_slice(q);
            self.kin_chain = problem.chain.id();
            self.kin_valid = true;
        }
        let tip = self.kin.frames()[self.n];
        let mut e = [0.0; 6];
        problem.task.residual(ctx.target, &tip, &mut e[..m]);
        self.residual[..m].copy_from_slice(&e[..m]);
        tip
    }

    /// [`Extended::first_order`] by the chain rule.
    pub fn first_order_chain(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) {
        self.gram_state = None;
        let (n, m) = (self.n, self.m);
        let tip = self.chain_residual(problem, ctx, q);
        let mp = m.min(3);
        for j in 0..n {
            let d = self.kin.dp(n, j);
            for a in 0..mp {
                self.jac[a + m * j] = -d[a];
            }
            if problem.task == Task::Pose {
                let dr = self.kin.dr(n, j);
                let r: Mat3<Dual64> =
                    std::array::from_fn(|a| std::array::from_fn(|b| Dual64::new(tip.r[a][b], dr[a][b])));
                let o = orientation_error(&ctx.target.rotation, &r);
                for a in 0..3 {
                    self.jac[3 + a + m * j] = o[a].eps;
                }
            }
        }
        self.grad.fill(0.0);
        let tc =
            TermContext { q, frames: self.kin.frames(), q_prev: ctx.q_prev, t: ctx.t, chain: &problem.chain };
        let mut acc = Accumulator {
            value: 0.0,
            grad: &mut self.grad,
            hess: &mut [],
            scratch: &mut self.acc_scratch,
            frame_grad: &mut self.acc_frames,
            frame_hess: &mut [],
            pending: false,
        };
        problem.objective.accumulate(&tc, &self.kin, &mut acc);
        self.phi = acc.value;
        if problem.objective.needs_automatic() {
            for j in 0..n {
                for (i, qi) in self.qd.iter_mut().enumerate() {
                    *qi = Dual64::new(q[i], if i == j { 1.0 } else { 0.0 });
                }
                for f in 0..=n {
                    self.frames_d[f] = self.kin.dual_frame(f, j);
                }
                let tc = TermContext {
                    q: &self.qd,
                    frames: &self.frames_d,
                    q_prev: ctx.q_prev,
                    t: ctx.t,
                    chain: &problem.chain,
                };
                let v = problem.objective.value_automatic(&tc);
                self.grad[j] += v.eps;
                if j == 0 {
                    self.phi += v.re;
                }
            }
        }
    }

    /// [`Extended::first_order`] by automatic differentiation (`n` dual passes of the kinematics and
    /// the objective): the reference.
    pub fn first_order_ad(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) {
        self.gram_state = None;
        let (n, m) = (self.n, self.m);
        let mut eps = [Dual64::from(0.0); 6];
        for i in 0..n {
            for (j, qj) in self.qd.iter_mut().enumerate() {
                *qj = Dual64::new(q[j], if i == j { 1.0 } else { 0.0 });
            }
            forward(&problem.chain, &self.qd, &mut self.frames_d);
            problem.task.residual(ctx.target, &self.frames_d[n], &mut eps[..m]);
            for a in 0..m {
                self.jac[a + m * i] = eps[a].eps;
            }
            let phi = value(problem, ctx, &self.qd, &self.frames_d);
            self.grad[i] = phi.eps;
            if i == 0 {
                self.phi = phi.re;
                for a in 0..m {
                    self.residual[a] = eps[a].re;
                }
            }
        }
    }

    /// The Cholesky factor of `J Jᵀ` of the last evaluation, factored once per evaluation.
    fn gram(&mut self) -> Result<&Gram<f64>, RankDeficient> {
        if self.gram_state.is_none() {
            self.gram_state = Some(self.gram.factor(&self.jac, self.m, self.n).is_ok());
        }
        if self.gram_state == Some(true) { Ok(&self.gram) } else { Err(RankDeficient) }
    }

    /// Projects `v` onto ker J of the last evaluation in place, `v ← (I − J⁺J) v`.
    pub fn project_onto_kernel(&mut self, v: &mut [f64]) -> Result<(), RankDeficient> {
        self.gram()?;
        project_with(&self.gram, &self.jac, v);
        Ok(())
    }

    /// Carries the reference basis `n0` to ker J of the last evaluation ([`crate::inverse::nullspace::carry`]);
    /// `scratch` has length n.
    pub fn carry_basis(&mut self, n0: &mut DMatrix<f64>, scratch: &mut [f64]) -> Result<f64, RankDeficient> {
        self.gram()?;
        Ok(carry_with(&self.gram, &self.jac, n0, scratch))
    }

    /// Completes `ε` after [`Extended::first_order`]: the optimality block `−N(q)ᵀ∇φₑ`.
    pub fn finish_value(&mut self, n0: &DMatrix<f64>) -> Result<(), RankDeficient> {
        self.scratch.copy_from_slice(&self.grad);
        self.gram()?;
        reduced_gradient_with(&self.gram, &self.jac, &mut self.scratch, n0, &mut self.z);
        for (c, z) in self.z.iter().enumerate() {
            self.residual[self.m + c] = -z;
        }
        Ok(())
    }

    /// `ε` at `q` (first-order passes only).
    pub fn value(
        &mut self,
        problem: &Problem,
        ctx: &EvalContext<'_>,
        n0: &DMatrix<f64>,
        q: &[f64],
    ) -> Result<(), RankDeficient> {
        self.first_order(problem, ctx, q);
        self.finish_value(n0)
    }

    /// `ε` and `J_e` at `q`, by the path [`Extended::set_derivatives`] chose.
    pub fn full(
        &mut self,
        problem: &Problem,
        ctx: &EvalContext<'_>,
        n0: &DMatrix<f64>,
        q: &[f64],
    ) -> Result<(), RankDeficient> {
        match self.mode {
            Derivatives::ChainRule => self.full_chain(problem, ctx, n0, q),
            Derivatives::Automatic => self.full_ad(problem, ctx, n0, q),
        }
    }

    /// [`Extended::full`] by the chain rule: [`Extended::second_order_task`], then
    /// [`Extended::second_order_objective`], then the assembly of `J_e` with `N₀`
    /// ([`Extended::assemble_full`]).
    pub fn full_chain(
        &mut self,
        problem: &Problem,
        ctx: &EvalContext<'_>,
        n0: &DMatrix<f64>,
        q: &[f64],
    ) -> Result<(), RankDeficient> {
        self.second_order_task(problem, ctx, q);
        self.second_order_objective(problem, ctx, q);
        self.assemble_full(n0)
    }

    /// The task part of [`Extended::full_chain`] at `q`: the frames and their first and second
    /// derivatives, the task block of `ε`, `∂ε_x/∂q` and `∂²ε_x/∂qᵢ∂q_k`.
    pub fn second_order_task(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) {
        self.gram_state = None;
        let (n, m) = (self.n, self.m);
        let tip = self.chain_residual(problem, ctx, q);
        let mp = m.min(3);
        for i in 0..n {
            let d = self.kin.dp(n, i);
            for a in 0..mp {
                self.jac[a + m * i] = -d[a];
            }
            for k in i..n {
                let d2 = self.kin.d2p(n, i, k);
                for a in 0..mp {
                    self.d2[(i * n + k) * m + a] = -d2[a];
                    self.d2[(k * n + i) * m + a] = -d2[a];
                }
            }
        }
        if problem.task == Task::Pose {
            for i in 0..n {
                let ri = self.kin.dr(n, i);
                for k in i..n {
                    let rk = self.kin.dr(n, k);
                    let rik = self.kin.d2r(n, i, k);
                    let r: Mat3<HyperDual64> = std::array::from_fn(|a| {
                        std::array::from_fn(|b| HyperDual64::new(tip.r[a][b], ri[a][b], rk[a][b], rik[a][b]))
                    });
                    let o = orientation_error(&ctx.target.rotation, &r);
                    for a in 0..3 {
                        self.d2[(i * n + k) * m + 3 + a] = o[a].eps1eps2;
                        self.d2[(k * n + i) * m + 3 + a] = o[a].eps1eps2;
                    }
                    if i == k {
                        for a in 0..3 {
                            self.jac[3 + a + m * i] = o[a].eps1;
                        }
                    }
                }
            }
        }
    }

    /// The objective part of [`Extended::full_chain`] at `q`, after [`Extended::second_order_task`]
    /// at the same `q` (its frame derivatives are used): `φₑ`, `∇φₑ` and `∇²φₑ`.
    pub fn second_order_objective(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) {
        let n = self.n;
        debug_assert!(self.kin_cached(&problem.chain, q));
        self.grad.fill(0.0);
        self.hess.fill(0.0);
        let tc =
            TermContext { q, frames: self.kin.frames(), q_prev: ctx.q_prev, t: ctx.t, chain: &problem.chain };
        let mut acc = Accumulator {
            value: 0.0,
            grad: &mut self.grad,
            hess: &mut self.hess,
            scratch: &mut self.acc_scratch,
            frame_grad: &mut self.acc_frames,
            frame_hess: &mut self.acc_frame_hess,
            pending: false,
        };
        problem.objective.accumulate(&tc, &self.kin, &mut acc);
        self.phi = acc.value;
        if problem.objective.needs_automatic() {
            for i in 0..n {
                for k in i..n {
                    for (j, qj) in self.qh.iter_mut().enumerate() {
                        let e1 = if j == i { 1.0 } else { 0.0 };
                        let e2 = if j == k { 1.0 } else { 0.0 };
                        *qj = HyperDual64::new(q[j], e1, e2, 0.0);
                    }
                    for f in 0..=n {
                        self.frames_h[f] = self.kin.hyper_frame(f, i, k);
                    }
                    let tc = TermContext {
                        q: &self.qh,
                        frames: &self.frames_h,
                        q_prev: ctx.q_prev,
                        t: ctx.t,
                        chain: &problem.chain,
                    };
                    let v = problem.objective.value_automatic(&tc);
                    self.hess[i + n * k] += v.eps1eps2;
                    if i == k {
                        self.grad[i] += v.eps1;
                    }
                    if i == 0 && k == 0 {
                        self.phi += v.re;
                    }
                }
            }
        }
        for k in 0..n {
            for i in k + 1..n {
                self.hess[i + n * k] = self.hess[k + n * i];
            }
        }
    }

    /// The assembly of `J_e` with `N₀` after [`Extended::second_order_task`] and
    /// [`Extended::second_order_objective`] (the last part of [`Extended::full_chain`]).
    pub fn assemble_full(&mut self, n0: &DMatrix<f64>) -> Result<(), RankDeficient> {
        self.assemble(n0, true)
    }

    /// [`Extended::full`] by automatic differentiation (`n(n+1)/2` hyper-dual passes of the
    /// kinematics and the objective): the reference.
    pub fn full_ad(
        &mut self,
        problem: &Problem,
        ctx: &EvalContext<'_>,
        n0: &DMatrix<f64>,
        q: &[f64],
    ) -> Result<(), RankDeficient> {
        self.gram_state = None;
        let (n, m) = (self.n, self.m);
        let mut eps = [HyperDual64::from(0.0); 6];
        for i in 0..n {
            for k in i..n {
                for (j, qj) in self.qh.iter_mut().enumerate() {
                    let e1 = if j == i { 1.0 } else { 0.0 };
                    let e2 = if j == k { 1.0 } else { 0.0 };
                    *qj = HyperDual64::new(q[j], e1, e2, 0.0);
                }
                forward(&problem.chain, &self.qh, &mut self.frames_h);
                problem.task.residual(ctx.target, &self.frames_h[n], &mut eps[..m]);
                let phi = value(problem, ctx, &self.qh, &self.frames_h);
                for a in 0..m {
                    self.d2[(i * n + k) * m + a] = eps[a].eps1eps2;
                    self.d2[(k * n + i) * m + a] = eps[a].eps1eps2;
                }
                self.hess[i + n * k] = phi.eps1eps2;
                self.hess[k + n * i] = phi.eps1eps2;
                if i == k {
                    for a in 0..m {
                        self.jac[a + m * i] = eps[a].eps1;
                    }
                    self.grad[i] = phi.eps1;
                }
                if i == 0 && k == 0 {
                    self.phi = phi.re;
                    for a in 0..m {
                        self.residual[a] = eps[a].re;
                    }
                }
            }
        }
        self.assemble(n0, false)
    }

    /// Completes `ε` and fills `J_e` from `∂ε_x/∂q`, `∂²ε_x/∂q²`, `∇φₑ`, `∇²φₑ`: in closed form
    /// ([`Extended::assemble_closed`]) when `closed`, else (the reference) per column `k` the
    /// optimality term on duals whose parts are the derivatives along `q_k`.
    fn assemble(&mut self, n0: &DMatrix<f64>, closed: bool) -> Result<(), RankDeficient> {
        let (n, m) = (self.n, self.m);
        self.finish_value(n0)?;
        if closed {
            return self.assemble_closed(n0);
        }
        for k in 0..n {
            for a in 0..m {
                self.je[(a, k)] = -self.jac[a + m * k];
            }
            for j in 0..n {
                for a in 0..m {
                    self.jd[a + m * j] = Dual64::new(self.jac[a + m * j], self.d2[(j * n + k) * m + a]);
                }
                self.gd[j] = Dual64::new(self.grad[j], self.hess[j + n * k]);
            }
            reduced_gradient(&self.jd, m, &mut self.gd, n0, &mut self.zd)?;
            for (c, z) in self.zd.iter().enumerate() {
                self.je[(m + c, k)] = z.eps;
            }
        }
        Ok(())
    }

    /// The optimality rows of `J_e` in closed form (chain-rule path): with `G = J Jᵀ`,
    /// `y = G⁻¹ J g`, `u = Jᵀ y`, and along `q_k` the derivatives `J' = ∂J/∂q_k`, `g' = ∂g/∂q_k`,
    /// `w = J'ᵀ y`, `y' = G⁻¹ (J'(g − u) + J (g' − w))`, the row block is `N₀ᵀ (g' − w − Jᵀ y')`
    /// (the derivative of `N₀ᵀ (g − Jᵀ G⁻¹ J g)`); one `f64` Cholesky factor for all columns.
    fn assemble_closed(&mut self, n0: &DMatrix<f64>) -> Result<(), RankDeficient> {
        let (n, m) = (self.n, self.m);
        let gram = *self.gram()?;
        let mut y = [0.0; MAX_TASK];
        for a in 0..m {
            y[a] = (0..n).map(|j| self.jac[a + m * j] * self.grad[j]).sum();
        }
        gram.solve(&mut y);
        for j in 0..n {
            let u: f64 = (0..m).map(|a| self.jac[a + m * j] * y[a]).sum();
            self.scratch[j] = self.grad[j] - u;
        }
        for k in 0..n {
            for a in 0..m {
                self.je[(a, k)] = -self.jac[a + m * k];
            }
            let mut b = [0.0; MAX_TASK];
            for j in 0..n {
                let d2 = &self.d2[(j * n + k) * m..(j * n + k + 1) * m];
                let w: f64 = (0..m).map(|a| d2[a] * y[a]).sum();
                let gw = self.hess[j + n * k] - w;
                self.v[j] = gw;
                let gu = self.scratch[j];
                for a in 0..m {
                    b[a] += d2[a] * gu + self.jac[a + m * j] * gw;
                }
            }
            gram.solve(&mut b);
            for j in 0..n {
                let jy: f64 = (0..m).map(|a| self.jac[a + m * j] * b[a]).sum();
                self.v[j] -= jy;
            }
            for c in 0..n - m {
                let col = n0.column(c);
                self.je[(m + c, k)] = (0..n).map(|j| self.v[j] * col[j]).sum();
            }
        }
        Ok(())
    }

    /// `‖ε‖₂` of the last evaluation.
    pub fn residual_norm(&self) -> f64 {
        self.residual.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

#[inline]
fn value<T: EvalScalar>(problem: &Problem, ctx: &EvalContext<'_>, q: &[T], frames: &[Frame<T>]) -> T {
    problem.objective.value(&TermContext { q, frames, q_prev: ctx.q_prev, t: ctx.t, chain: &problem.chain })
}

/// `F(q) − X_d = −ε` at `q` (its Jacobian is `J_e`), for checks against finite differences.
pub fn offset_task_vector(
    ext: &mut Extended,
    problem: &Problem,
    ctx: &EvalContext<'_>,
    n0: &DMatrix<f64>,
    q: &[f64],
) -> Result<Vec<f64>, RankDeficient> {
    ext.value(problem, ctx, n0, q)?;
    Ok(ext.residual.iter().map(|e| -e).collect())
}
