//! The iterative inverse geometric model (paper section 2): at one path sample, iterate on the joint
//! positions until the extended error vanishes.
//!
//! ```text
//! q_{c+1} = q_c + η Δq_c                      (eq. 6),  0 < η < 2
//! ε_c     = X_d − F(q_c)                      (eq. 7)
//! stop when ‖ε_c‖₂ < ε_lim                   (eq. 9), or after N_max corrections
//! Newton:          Δq_c = J_e⁻¹ ε_c                                   (eq. 18)
//! inversion-free:  Δq_c = J_eᵀ ε_c · (ε_cᵀ ε_c) / (2 ‖J_eᵀ ε_c‖²)      (eqs. 22–23)
//! ```
//!
//! **Jacobian reuse** ([`JacobianPolicy::Reuse`], Newton only): the LU factor of the last `J_e` (from
//! this or an earlier sample) is kept, and a correction `Δq = J_e,old⁻¹ ε` (a chord step) is tried
//! first. It is accepted when it lowers `‖ε‖₂`; when it does not reach `ε_lim` (or is rejected) the
//! sample continues with full Newton steps (`J_e` rebuilt at every further correction), so at most
//! one chord step is taken per sample; a factor is kept for as long as its chord steps converge and
//! contract `‖ε‖₂` by at least a factor 10 ([`CHORD_CONTRACTION`]).
//! A factor whose chord step contracted less (but converged) is **refreshed in stages** over the
//! next converged samples ([`REFRESH_STAGES`], chain-rule derivatives): `J_e` is evaluated at that
//! sample's solution `q_r` one part per sample (the task's second derivatives; the objective's;
//! the assembly with the current `N₀`, the LU factor and its inverse) in a second workspace, and
//! replaces the kept factor when complete. Meanwhile chord steps use the old factor, and a chord
//! step that fails still rebuilds `J_e` at once (which ends the staged refresh). So no sample pays
//! for a whole `J_e` only because the factor aged: the cost is spread, and the worst case of a
//! tick is bounded by one stage plus the sample's own corrections.
//! The fixed point and the stopping test are the same, so a converged sample satisfies
//! `‖ε‖₂ < ε_lim` exactly as with [`JacobianPolicy::EveryIteration`]; only the cost changes (most
//! samples need one chord step and no `J_e` at all). [`Report::jacobians`] counts the `J_e`
//! evaluations.
//!
//! Non-convergence is a [`Status`], never an error. A singular or ill-conditioned `J_e` never produces
//! NaN: Newton falls back to the inversion-free step for that iteration; a rank-deficient task Jacobian
//! (kinematic singularity: the null space is undefined) stops with [`Status::Singular`]. The solver's
//! workspace is allocated once; [`Solver::solve`] allocates nothing.

use nalgebra::DMatrix;

use crate::inverse::extended::{Derivatives, EvalContext, Extended, Problem};
use crate::inverse::linalg::{LuSolver, NullSpace};
use crate::inverse::objective::SampleInfo;
use crate::inverse::task::Target;

/// The correction rule: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    /// `Δq = J_e⁻¹ ε` (eq. 18): quadratic convergence, needs a regular `J_e`.
    Newton,
    /// `Δq = J_eᵀ ε (εᵀε) / (2‖J_eᵀ ε‖²)` (eqs. 22–23): no inversion, linear convergence.
    InversionFree,
}

impl Rule {
    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Rule::Newton => "newton",
            Rule::InversionFree => "inversion_free",
        }
    }
}

/// When Newton rebuilds `J_e`: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianPolicy {
    /// At every correction (eq. 18 as printed).
    #[default]
    EveryIteration,
    /// Try a chord step with the last factor first, keep the factor while those steps converge,
    /// refresh a stale factor in stages over the next samples (module documentation).
    Reuse,
    /// As [`JacobianPolicy::Reuse`], but a stale factor is rebuilt whole at the next correction
    /// (no staged refresh): fewer `J_e` evaluations when corrections are rare, a slower tick when
    /// one is needed.
    ReuseUnstaged,
}

impl JacobianPolicy {
    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            JacobianPolicy::EveryIteration => "every_iteration",
            JacobianPolicy::Reuse => "reuse",
            JacobianPolicy::ReuseUnstaged => "reuse_unstaged",
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Correction rule.
    pub rule: Rule,
    /// Step factor η, `0 < η < 2`.
    pub eta: f64,
    /// Tolerance ε_lim on `‖ε‖₂`.
    pub eps_lim: f64,
    /// Largest number of corrections per sample, N_max.
    pub n_max: usize,
    /// Newton falls back to the inversion-free step when the LU pivot ratio of `J_e` is below this.
    pub pivot_ratio_min: f64,
    /// When Newton rebuilds `J_e` (ignored by the inversion-free rule).
    pub jacobian: JacobianPolicy,
    /// How [`crate::control::tracker::Tracker`] starts each sample's iteration (the solver itself starts from
    /// whatever `q` it is given).
    pub warm_start: WarmStart,
}

/// The first iterate of a path sample: a closed set. The extrapolations use the previous samples'
/// solutions (`q_{k−1}`, `q_{k−2}`, `q_{k−3}`) through their Newton root estimates
/// ([`Solver::root_estimate`]): the roots are extrapolated across ker J and the increments
/// `r_j − q_{j−1}` along it, so the tolerance-level error of the accepted solutions is not amplified
/// (see `Tracker` in [`crate::control::tracker`]). They apply only when those samples converged; otherwise
/// the previous solution is used. The solved equations and the stopping test are the same, so only
/// the number of corrections changes; `q_prev` of the objective terms stays `q_{k−1}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmStart {
    /// `q_{k−1}` (the paper's choice).
    #[default]
    Previous,
    /// `2 r_{k−1} − r_{k−2} + P (e_{k−1} − e_{k−2})` (error `O(Δt²)` on a smooth joint trajectory).
    Linear,
    /// `3 r_{k−1} − 3 r_{k−2} + r_{k−3} + P (e_{k−1} − 2e_{k−2} + e_{k−3})` (error `O(Δt³)`); `r`: root
    /// estimates, `e = q − r`, `P = I − J⁺J`.
    Quadratic,
}

impl WarmStart {
    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            WarmStart::Previous => "previous",
            WarmStart::Linear => "linear",
            WarmStart::Quadratic => "quadratic",
        }
    }

    /// How many earlier solutions the extrapolation needs besides `q_{k−1}`.
    pub fn history(self) -> usize {
        match self {
            WarmStart::Previous => 0,
            WarmStart::Linear => 1,
            WarmStart::Quadratic => 2,
        }
    }
}

impl Default for Settings {
    /// The reference settings: Newton with `J_e` at every correction, η = 1, ε_lim = 1e-6, N_max = 50.
    fn default() -> Self {
        Settings {
            rule: Rule::Newton,
            eta: 1.0,
            eps_lim: 1e-6,
            n_max: 50,
            pivot_ratio_min: 1e-13,
            jacobian: JacobianPolicy::EveryIteration,
            warm_start: WarmStart::Previous,
        }
    }
}

impl Settings {
    /// Checks the ranges: `0 < η < 2`, `ε_lim > 0`, `N_max ≥ 1`.
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.eta > 0.0 && self.eta < 2.0) {
            return Err(crate::Error::parameter("eta", self.eta, "0 < eta < 2"));
        }
        if !(self.eps_lim > 0.0 && self.eps_lim.is_finite()) {
            return Err(crate::Error::parameter("eps_lim", self.eps_lim, "a finite tolerance > 0"));
        }
        if self.n_max == 0 {
            return Err(crate::Error::parameter("n_max", self.n_max, "at least 1"));
        }
        Ok(())
    }
}

/// Why a solve stopped: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// `‖ε‖₂ < ε_lim`.
    Converged,
    /// N_max corrections without convergence.
    IterationLimit,
    /// The correction vanished (or the inversion-free direction `J_eᵀε` is zero) before convergence.
    Stalled,
    /// The task Jacobian is rank-deficient (kinematic singularity): `q` is left at the last regular iterate.
    Singular,
    /// A non-finite value appeared (bad target or diverging iterate): `q` is left at the last finite iterate.
    NonFinite,
    /// Set by the controller ([`crate::control::Controller`]), never by the solver: the joint
    /// limits kept the task from being met at this tick (the task step was scaled or the saturated
    /// joints could not do it); the tip lags behind the target and catches up when it can.
    Lagging,
    /// Set by the controller: the extended model found no solution within N_max corrections from the
    /// current configuration (the target is out of reach, beyond the joint ranges, or too far for one
    /// tick) and the limited step did not meet it either; the tip moves towards the target within
    /// the limits in a damped way and stays at the nearest reachable point it finds. (A singular,
    /// stalled or non-finite solve keeps its own status.)
    Unreachable,
    /// Set by the controller: the solve did not converge while an obstacle constraint is violated at
    /// the command (the arm is inside an obstacle's margin: it started there, or the obstacle moved
    /// into it). There the penalty's optimality rows cannot vanish to ε_lim in floating point, and
    /// the solver's own status (stalled, iteration limit) would hide the cause.
    Obstructed,
    /// Set by the controller: the tick's target was refused (non-finite, or its rotation not a
    /// proper rotation: not orthonormal, or mirrored with det −1); the last valid target was tracked
    /// instead ([`crate::control::Faults::target_refused`]).
    TargetRefused,
}

impl Status {
    /// The name written in reports.
    pub fn name(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::IterationLimit => "iteration_limit",
            Status::Stalled => "stalled",
            Status::Singular => "singular",
            Status::NonFinite => "non_finite",
            Status::Lagging => "lagging",
            Status::Unreachable => "unreachable",
            Status::Obstructed => "obstructed",
            Status::TargetRefused => "target_refused",
        }
    }
}

/// The outcome of one sample's solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// Corrections applied.
    pub iterations: usize,
    /// Final `‖ε‖₂`.
    pub residual: f64,
    /// `‖ε‖₂` at the first iterate (the warm start): how good the prediction was.
    pub initial_residual: f64,
    /// Why it stopped.
    pub status: Status,
    /// Newton iterations that fell back to the inversion-free step.
    pub fallbacks: usize,
    /// `J_e` evaluations (one per correction unless [`JacobianPolicy::Reuse`]).
    pub jacobians: usize,
    /// The stage of a staged `J_e` refresh this sample carried out (`1..=`[`REFRESH_STAGES`]), or 0.
    pub refresh_stage: u8,
}

/// The solver: settings, the reference null-space basis `N₀` and a preallocated workspace.
#[derive(Debug)]
pub struct Solver {
    settings: Settings,
    ext: Extended,
    n0: DMatrix<f64>,
    /// The SVD workspace of the basis refreshes.
    kernel: NullSpace,
    lu: LuSolver,
    dq: Vec<f64>,
    q_try: Vec<f64>,
    scratch: Vec<f64>,
    refreshes: usize,
    /// Whether `lu` holds a usable factor of a recent `J_e` (for [`JacobianPolicy::Reuse`]).
    lu_valid: bool,
    /// Whether the last chord step contracted `‖ε‖₂` by less than [`CHORD_CONTRACTION`]: the next
    /// correction then rebuilds `J_e`.
    lu_stale: bool,
    /// The solution of the last solve when it converged (`converged`), for [`Solver::root_estimate`].
    converged_q: Vec<f64>,
    converged: bool,
    /// The configuration of the last carry of `N₀` (`carried`: there was one).
    q_carry: Vec<f64>,
    carried: bool,
    /// The staged refresh of a stale factor.
    refresh: Refresh,
}

/// Samples a staged refresh of `J_e` takes, one stage each: the task's second derivatives, the
/// objective's first and second derivatives, then the assembly with `N₀`, the LU factor and its
/// inverse.
pub const REFRESH_STAGES: u8 = 3;

/// A `J_e` evaluated stage by stage at a stored sample (see the module documentation).
#[derive(Debug)]
struct Refresh {
    /// The next stage, `1..=REFRESH_STAGES`; 0 when idle.
    stage: u8,
    ext: Extended,
    lu: LuSolver,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    target: Target,
    t: f64,
}

/// The outcome of a chord step.
enum Chord {
    Accepted { converged: bool },
    Rejected,
}

/// With [`JacobianPolicy::Reuse`], `N₀` is carried to a sample's warm start only when some joint
/// moved by more than this (rad, or m for prismatic joints) since the last carry. In between,
/// `N(q) = (I − J⁺J)N₀` is still an exact basis of ker J (the root of `F` does not depend on `N₀`),
/// only slightly non-orthonormal, and a kept `J_e` factor stays consistent with the optimality rows.
/// Every-iteration Newton carries at every sample, so its iterates, hence its results, depend on
/// the path point only (with a posture objective, lap-to-lap repeatable to rounding).
pub const CARRY_STEP: f64 = 0.01;

/// With [`JacobianPolicy::Reuse`], a chord step that leaves `‖ε‖₂` above this fraction of its
/// value before the step marks the kept factor stale. A fresh factor contracts quadratically; a
/// stale one also makes the root estimates of [`Solver::root_estimate`] (hence the extrapolated
/// warm starts) inaccurate. On the 3-D pose scenario `s3d_pose_circle_box` (variant `fast`) this
/// took the share of corrected samples from 34 % to 1.8 % and the instructions per sample down 19 %.
pub const CHORD_CONTRACTION: f64 = 0.1;

/// Below this column norm the carried basis is replaced by a fresh SVD basis.
const CARRY_MIN: f64 = 0.5;

impl Solver {
    /// A solver for `problem`, with the reference basis taken at `q0`.
    pub fn new(problem: &Problem, settings: Settings, q0: &[f64]) -> crate::Result<Self> {
        problem.validate()?;
        settings.validate()?;
        problem.chain.check_q(q0)?;
        let (n, m) = (problem.dof(), problem.task.dim());
        let mut s = Solver {
            settings,
            ext: Extended::new(n, m),
            n0: DMatrix::zeros(n, n - m),
            kernel: NullSpace::new(m, n),
            lu: LuSolver::new(n),
            dq: vec![0.0; n],
            q_try: vec![0.0; n],
            scratch: vec![0.0; n],
            refreshes: 0,
            lu_valid: false,
            lu_stale: false,
            converged_q: vec![0.0; n],
            converged: false,
            q_carry: vec![0.0; n],
            carried: false,
            refresh: Refresh {
                stage: 0,
                ext: Extended::new(n, m),
                lu: LuSolver::new(n),
                q: vec![0.0; n],
                q_prev: vec![0.0; n],
                target: Target::at([0.0; 3]),
                t: 0.0,
            },
        };
        // The reference basis from the task Jacobian at the tip's own pose (zero error: there the
        // rows are the geometric Jacobian's, whatever the orientation of the tip).
        let mut frames = vec![crate::kinematics::forward::Frame::default(); n + 1];
        crate::kinematics::forward::forward(&problem.chain, q0, &mut frames);
        let target = Target { position: frames[n].p, rotation: frames[n].r };
        let ctx = EvalContext { target: &target, q_prev: q0, t: 0.0 };
        s.ext.first_order(problem, &ctx, q0);
        s.refresh_basis(m)?;
        Ok(s)
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The current reference basis `N₀` (n × (n − m)).
    pub fn basis(&self) -> &DMatrix<f64> {
        &self.n0
    }

    /// How many times the carried basis was replaced by a fresh SVD basis.
    pub fn refreshes(&self) -> usize {
        self.refreshes
    }

    /// Projects `v` onto ker J of the last evaluation, `v ← (I − J⁺J) v`; `false` (and `v`
    /// untouched) when that `J` is rank-deficient. Allocates nothing.
    pub fn project_onto_kernel(&mut self, v: &mut [f64]) -> bool {
        self.ext.project_onto_kernel(v).is_ok()
    }

    /// The workspace of the last evaluation (residual, `J_e`, gradients).
    pub fn extended(&self) -> &Extended {
        &self.ext
    }

    /// Chooses how `F` and `J_e` are differentiated (default: the exact chain rule; the automatic
    /// path is the reference, see [`crate::inverse::extended`]).
    pub fn set_derivatives(&mut self, mode: Derivatives) {
        self.ext.set_derivatives(mode);
    }

    fn refresh_basis(&mut self, m: usize) -> crate::Result<()> {
        debug_assert_eq!(self.ext.task_jacobian().len(), m * self.n0.nrows());
        self.kernel.compute(self.ext.task_jacobian())?;
        let r = self.n0.ncols();
        for c in 0..r.min(self.kernel.dim()) {
            let col = self.kernel.basis_column(c);
            for (i, v) in col.iter().enumerate() {
                self.n0[(i, c)] = *v;
            }
        }
        self.refreshes += 1;
        // A new basis changes the optimality rows of J_e: an old factor no longer approximates it.
        self.lu_valid = false;
        self.refresh.stage = 0;
        Ok(())
    }

    /// Solves one path sample in place: `q` enters as the warm start and leaves as the solution (or the
    /// last regular iterate, see [`Status`]). Calls the objective's `begin_sample` first.
    pub fn solve(
        &mut self,
        problem: &mut Problem,
        target: &Target,
        sample: &SampleInfo<'_>,
        q: &mut [f64],
    ) -> Report {
        problem.objective.begin_sample(sample);
        self.converged = false;
        let st = self.settings;
        let m = problem.task.dim();
        let mut report = Report {
            iterations: 0,
            residual: f64::NAN,
            initial_residual: f64::NAN,
            status: Status::NonFinite,
            fallbacks: 0,
            jacobians: 0,
            refresh_stage: 0,
        };
        if !target.is_finite() || q.iter().any(|v| !v.is_finite()) {
            return report;
        }
        let ctx = EvalContext { target, q_prev: sample.q_prev, t: sample.t };
        // Iteration 0: carry N₀ to the warm start (with Jacobian reuse only when the joints moved by
        // more than CARRY_STEP since the last carry), then evaluate ε.
        self.ext.first_order(problem, &ctx, q);
        let reuse = st.rule == Rule::Newton && st.jacobian != JacobianPolicy::EveryIteration;
        let moved =
            !reuse || !self.carried || q.iter().zip(&self.q_carry).any(|(a, b)| (a - b).abs() > CARRY_STEP);
        let carried = if moved {
            self.q_carry.copy_from_slice(q);
            self.carried = true;
            self.ext.carry_basis(&mut self.n0, &mut self.scratch)
        } else {
            Ok(1.0)
        };
        match carried {
            Ok(quality) if quality >= CARRY_MIN => {}
            Ok(_) => {
                if self.refresh_basis(m).is_err() {
                    report.status = Status::NonFinite;
                    return report;
                }
            }
            Err(_) => {
                report.status = Status::Singular;
                return report;
            }
        }
        if self.ext.finish_value(&self.n0).is_err() {
            report.status = Status::Singular;
            return report;
        }
        // A stale factor being refreshed in stages still serves chord steps until the refresh ends.
        let mut fresh = !self.lu_valid || (self.lu_stale && self.refresh.stage == 0);
        report.initial_residual = self.ext.residual_norm();
        loop {
            let res = self.ext.residual_norm();
            report.residual = res;
            if !res.is_finite() {
                report.status = Status::NonFinite;
                return report;
            }
            if res < st.eps_lim {
                report.status = Status::Converged;
                self.converged_q.copy_from_slice(q);
                self.converged = true;
                if st.jacobian == JacobianPolicy::Reuse && report.jacobians == 0 {
                    report.refresh_stage = self.advance_refresh(problem, &ctx, q);
                }
                return report;
            }
            if report.iterations >= st.n_max {
                report.status = Status::IterationLimit;
                return report;
            }
            if reuse && !fresh {
                match self.chord_step(problem, &ctx, q, res) {
                    Chord::Accepted { converged } => {
                        report.iterations += 1;
                        fresh = !converged;
                        continue;
                    }
                    // Not a descent (or not computable): rebuild J_e at q below, which also
                    // restores ε(q) in `self.ext`.
                    Chord::Rejected => {}
                }
            }
            report.jacobians += 1;
            if self.ext.full(problem, &ctx, &self.n0, q).is_err() {
                report.status = Status::Singular;
                return report;
            }
            let newton_ok = st.rule == Rule::Newton && {
                self.dq.copy_from_slice(&self.ext.residual);
                let ratio = self.lu.factor(&self.ext.je);
                self.lu_valid = matches!(ratio, Some(r) if r >= st.pivot_ratio_min);
                self.lu_stale = false;
                self.refresh.stage = 0;
                self.lu_valid && self.lu.solve_factored(&mut self.dq)
            };
            // Within a sample, once J_e was rebuilt the remaining corrections are plain Newton steps
            // (a chord step is only tried first, with a factor from an earlier sample).
            fresh = true;
            if st.rule == Rule::Newton && !newton_ok {
                report.fallbacks += 1;
            }
            if !newton_ok && !self.inversion_free_step() {
                report.status = Status::Stalled;
                return report;
            }
            let mut step2 = 0.0;
            let mut q2 = 0.0;
            for j in 0..q.len() {
                self.q_try[j] = q[j] + st.eta * self.dq[j];
                step2 += (st.eta * self.dq[j]).powi(2);
                q2 += q[j] * q[j];
            }
            if self.q_try.iter().any(|v| !v.is_finite()) {
                report.status = Status::NonFinite;
                return report;
            }
            if step2.sqrt() <= f64::EPSILON * (1.0 + q2.sqrt()) {
                report.status = Status::Stalled;
                return report;
            }
            // Evaluate at the new iterate; keep the old one if it is singular or not finite.
            if self.ext.value(problem, &ctx, &self.n0, &self.q_try).is_err() {
                report.iterations += 1;
                report.status = Status::Singular;
                let _ = self.ext.value(problem, &ctx, &self.n0, q);
                report.residual = self.ext.residual_norm();
                return report;
            }
            q.copy_from_slice(&self.q_try);
            report.iterations += 1;
        }
    }

    /// After a converged sample at `q` that evaluated no `J_e`: carries out the next stage of the
    /// staged refresh, or starts one (at `q`, work from the next sample on) when the factor is
    /// stale. Returns the stage carried out (0: none). With automatic derivatives (not split into
    /// stages) a stale factor is rebuilt at the next correction instead.
    fn advance_refresh(&mut self, problem: &Problem, ctx: &EvalContext<'_>, q: &[f64]) -> u8 {
        let r = &mut self.refresh;
        if r.stage == 0 {
            if self.lu_stale && self.lu_valid && self.ext.derivatives() == Derivatives::ChainRule {
                r.q.copy_from_slice(q);
                r.q_prev.copy_from_slice(ctx.q_prev);
                r.target = *ctx.target;
                r.t = ctx.t;
                r.stage = 1;
            }
            return 0;
        }
        let stage = r.stage;
        let at = EvalContext { target: &r.target, q_prev: &r.q_prev, t: r.t };
        match stage {
            1 => r.ext.second_order_task(problem, &at, &r.q),
            2 => r.ext.second_order_objective(problem, &at, &r.q),
            _ => {
                r.stage = 0;
                let ok = r.ext.assemble_full(&self.n0).is_ok()
                    && matches!(r.lu.factor(&r.ext.je), Some(p) if p >= self.settings.pivot_ratio_min)
                    && r.lu.prepare_inverse();
                if ok {
                    std::mem::swap(&mut self.lu, &mut r.lu);
                    self.lu_stale = false;
                }
                return stage;
            }
        }
        r.stage += 1;
        stage
    }

    /// The Newton estimate of the exact root next to a converged solution `q`:
    /// `q* ≈ q + J_e⁻¹ ε(q)`, with the kept factor of a recent `J_e`; `q` must be the solution the
    /// last [`Solver::solve`] returned with [`Status::Converged`] (the residual at hand is at that
    /// point), else this returns `false`. A solution accepted at
    /// `‖ε‖₂` just below ε_lim is off the root by up to `‖J_e⁻¹‖·ε_lim`; this estimate is off by
    /// `O(‖ε‖²)` plus `‖J_e,old⁻¹ − J_e⁻¹‖·‖ε‖`, so extrapolating from it does not amplify the tolerance
    /// noise of the solutions. Writes `out` and returns `false` (leaving `out = q`) when there is no
    /// usable factor. Costs one solve with the factor; allocates nothing.
    pub fn root_estimate(&mut self, q: &[f64], out: &mut [f64]) -> bool {
        out.copy_from_slice(q);
        if !(self.lu_valid && self.converged && self.converged_q == q) {
            return false;
        }
        self.dq.copy_from_slice(&self.ext.residual);
        // Through the explicit inverse, built once per factor: with a good warm start the factor
        // changes only at the rare corrected samples.
        if !self.lu.solve_by_inverse(&mut self.dq) {
            return false;
        }
        for (o, d) in out.iter_mut().zip(&self.dq) {
            *o += d;
        }
        true
    }

    /// One chord step with the kept factor from `q` (whose `‖ε‖₂` is `res`, evaluated in `self.ext`):
    /// `q ← q + η J_e,old⁻¹ ε` when that lowers `‖ε‖₂`; otherwise `q` is kept (and `self.ext` holds
    /// the rejected iterate's values).
    fn chord_step(&mut self, problem: &mut Problem, ctx: &EvalContext<'_>, q: &mut [f64], res: f64) -> Chord {
        self.dq.copy_from_slice(&self.ext.residual);
        if !self.lu.solve_by_inverse(&mut self.dq) {
            self.lu_valid = false;
            return Chord::Rejected;
        }
        let eta = self.settings.eta;
        for j in 0..q.len() {
            self.q_try[j] = q[j] + eta * self.dq[j];
        }
        if self.q_try.iter().any(|v| !v.is_finite())
            || self.ext.value(problem, ctx, &self.n0, &self.q_try).is_err()
        {
            return Chord::Rejected;
        }
        let new = self.ext.residual_norm();
        if !new.is_finite() || new >= res {
            return Chord::Rejected;
        }
        q.copy_from_slice(&self.q_try);
        // The contraction of a chord step is about ‖I − J_e J_e,old⁻¹‖: a poor one says the factor
        // is stale, so the next correction rebuilds J_e (the step itself is kept).
        if new > CHORD_CONTRACTION * res {
            self.lu_stale = true;
        }
        Chord::Accepted { converged: new < self.settings.eps_lim }
    }

    /// `Δq = J_eᵀ ε (εᵀε) / (2‖J_eᵀ ε‖²)` into `self.dq`; false when `J_eᵀ ε = 0`.
    fn inversion_free_step(&mut self) -> bool {
        let je = &self.ext.je;
        let eps = &self.ext.residual;
        let n = eps.len();
        let ee: f64 = eps.iter().map(|v| v * v).sum();
        let mut gg = 0.0;
        for j in 0..n {
            let g: f64 = (0..n).map(|i| je[(i, j)] * eps[i]).sum();
            self.dq[j] = g;
            gg += g * g;
        }
        if !(gg > 0.0 && gg.is_finite()) {
            return false;
        }
        let s = ee / (2.0 * gg);
        for v in &mut self.dq {
            *v *= s;
        }
        true
    }
}
