//! One-shot inverse kinematics: a configuration within the joint position limits whose tip reaches a
//! target pose (or position), from any seed.
//!
//! Frames and units: the target is in the base frame (the chain's root link), positions in metres,
//! angles in radians; `q` has one entry per actuated joint, root first (radians, or metres for
//! prismatic joints). The errors are those of [`crate::inverse::task`]: the position error
//! `|p_d − p|` \[m\] and, for [`Task::Pose`], the angle of `R_d Rᵀ` \[rad\]; a [`Task::Planar`] target
//! reads `position[0..2]`, a [`Task::Position`] target `position`.
//!
//! Method: attempts of a damped Levenberg–Marquardt descent, the first from the seed and the others
//! from random configurations within the limits (ChaCha8 seeded by [`IkSettings::rng_seed`]), each
//! abandoned as soon as it stalls, until the [`Budget`] is spent. One iteration, with `e` the task
//! residual (position error and, for poses, the rotation vector `log(R_d Rᵀ)` of the robust log map
//! of [`crate::inverse::task`], exact at π) and `J` the tip's geometric Jacobian (task rows, in
//! place from the frames):
//!
//! ```text
//! Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e        λ = μ (‖e‖² + λ̄)        (m × m Cholesky, m ≤ 6)
//! q' = clamp(q + Δq, limits)       accepted if ‖e(q')‖ < ‖e(q)‖ (μ = 1), else μ ← 10 μ
//! ```
//!
//! The damping (Sugihara 2011) vanishes at a solution (Gauss–Newton's quadratic convergence) and
//! grows far from it; `λ̄` ([`IkSettings::damping`], 1e-9) is small enough that targets at a
//! singular configuration (an arm stretched out, a wrist aligned) still converge to 1e-5. An
//! attempt stalls when [`IkSettings::stall_window`] iterations lower `‖e‖²` by less than the factor
//! [`IkSettings::stall_ratio`].
//! Every iterate is clamped into the position limits, so a solution always lies within them;
//! continuous joints are unbounded during the descent and returned in the representation nearest
//! the seed (or, with [`Selection::NearestRest`], the rest posture). Among the solutions found,
//! [`Selection`] picks one; an attached [`ClearanceCheck`] rejects those whose clearance is below
//! its margin.
//!
//! [`Ik`] owns every buffer: after [`Ik::new`], [`Ik::solve`] allocates nothing (checked by
//! `tests/no_alloc.rs`), so a control loop may call it.
//!
//! ```
//! use elude::inverse::ik::{Budget, Ik, IkSettings};
//! use elude::inverse::task::{Target, Task};
//! use elude::kinematics::forward::tip_pose;
//! let chain = elude::model::robots::builtin("arm7")?;
//! let goal = tip_pose(&chain, &[0.3, 0.5, -0.2, -1.2, 0.4, 0.8, 0.1])?;
//! let settings = IkSettings { budget: Budget::attempts(100), ..IkSettings::default() };
//! let mut ik = Ik::new(&chain, Task::Pose, settings)?;
//! let seed = elude::inverse::ik::mid_range(&chain);
//! let r = ik.solve(&Target { position: goal.p, rotation: goal.r }, &seed)?;
//! assert!(r.solved() && r.position_error <= 1e-5 && r.orientation_error <= 1e-5);
//! let q = ik.solution(); // within the limits
//! # assert_eq!(q.len(), 7);
//! # Ok::<(), elude::Error>(())
//! ```

mod clearance;
pub(crate) mod descent;
mod result;
mod sampler;
mod settings;

pub use clearance::ClearanceCheck;
pub use result::{IkResult, IkStatus};
pub use settings::{Budget, IkSettings, Selection};

use std::f64::consts::{PI, TAU};
use std::time::Instant;

use crate::error::{Error, Result};
use crate::inverse::objective::TermContext;
use crate::inverse::task::{Target, Task};
use crate::model::chain::Chain;
use crate::model::joint::JointKind;
use descent::Descent;
use sampler::Sampler;

/// The middle of every joint's range (continuous joints: 0), the seed of TRAC-IK's benchmark.
pub fn mid_range(chain: &Chain) -> Vec<f64> {
    chain.ranges().iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect()
}

/// Largest deviation `max |R Rᵀ − I|` accepted for a target rotation.
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-6;

/// Checks that a target suits the task: finite and, for poses, a rotation (orthonormal within
/// [`ORTHONORMAL_TOLERANCE`], determinant +1).
pub fn check_target(task: Task, target: &Target) -> Result<()> {
    let m = task.dim().min(3);
    crate::error::check_finite("target.position", &target.position[..m])?;
    if task != Task::Pose {
        return Ok(());
    }
    let r = &target.rotation;
    if !target.is_finite() {
        return Err(Error::parameter("target.rotation", format!("{r:?}"), "finite entries"));
    }
    let mut dev = 0.0f64;
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum::<f64>() - if i == j { 1.0 } else { 0.0 };
            dev = dev.max(d.abs());
        }
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if dev > ORTHONORMAL_TOLERANCE || det <= 0.0 {
        return Err(Error::parameter(
            "target.rotation",
            format!("{r:?} (max |R Rᵀ − I| = {dev:.2e}, det = {det:.6})"),
            format!("a rotation matrix: orthonormal within {ORTHONORMAL_TOLERANCE:e}, determinant +1"),
        ));
    }
    Ok(())
}

/// `d` reduced to `[−π, π]` (the shorter way round a circle).
#[inline]
fn wrap(d: f64) -> f64 {
    d - TAU * (d / TAU).round()
}

/// A reusable IK solver for one chain and task (see the module documentation).
#[derive(Debug)]
pub struct Ik {
    chain: Chain,
    task: Task,
    settings: IkSettings,
    selection: Selection,
    clearance: Option<(Box<dyn ClearanceCheck>, f64)>,
    descent: Descent,
    sampler: Sampler,
    /// Sampling box (the joints' ranges; `[−π, π]` for continuous joints).
    range_lo: Vec<f64>,
    range_hi: Vec<f64>,
    continuous: Vec<bool>,
    seed: Vec<f64>,
    q: Vec<f64>,
    best: Vec<f64>,
    closest: Vec<f64>,
}

/// The errors and clearance of a kept configuration.
#[derive(Debug, Clone, Copy)]
struct Kept {
    score: f64,
    position: f64,
    orientation: f64,
    clearance: Option<f64>,
}

impl Ik {
    /// A solver for `task` on `chain`, returning the first solution found.
    pub fn new(chain: &Chain, task: Task, settings: IkSettings) -> Result<Self> {
        settings.validate()?;
        let n = chain.dof();
        let mut lower = vec![f64::NEG_INFINITY; n];
        let mut upper = vec![f64::INFINITY; n];
        let mut continuous = vec![false; n];
        let (mut range_lo, mut range_hi) = (vec![-PI; n], vec![PI; n]);
        for k in 0..n {
            let j = chain.actuated_joint(k);
            (range_lo[k], range_hi[k]) = j.range();
            match (j.kind, j.limits) {
                (JointKind::Continuous, _) | (_, None) => continuous[k] = j.kind != JointKind::Prismatic,
                (_, Some(l)) => (lower[k], upper[k]) = (l.lower, l.upper),
            }
        }
        Ok(Ik {
            chain: chain.clone(),
            task,
            settings,
            selection: Selection::FirstFound,
            clearance: None,
            descent: Descent::new(chain, task, lower, upper),
            sampler: Sampler::new(settings.rng_seed),
            range_lo,
            range_hi,
            continuous,
            seed: vec![0.0; n],
            q: vec![0.0; n],
            best: vec![0.0; n],
            closest: vec![0.0; n],
        })
    }

    /// Chooses which solution a solve returns (see [`Selection`]).
    pub fn with_selection(mut self, selection: Selection) -> Result<Self> {
        let n = self.chain.dof();
        match &selection {
            Selection::NearestRest(rest) => {
                if rest.len() != n {
                    return Err(Error::Dimension { what: "rest posture", expected: n, got: rest.len() });
                }
                crate::error::check_finite("rest", rest)?;
            }
            Selection::Objective(objective) => {
                for t in objective.terms() {
                    if let Some(d) = t.term.dof().filter(|d| *d != n) {
                        return Err(Error::parameter(
                            format!("objective term '{}'", t.term.name()),
                            format!("{d} joints"),
                            format!("a term for the robot's {n} joints"),
                        ));
                    }
                }
            }
            Selection::FirstFound | Selection::NearestSeed => {}
        }
        self.selection = selection;
        Ok(self)
    }

    /// Rejects solutions whose clearance (from `check`) is below `margin` \[m\].
    pub fn with_clearance(mut self, check: Box<dyn ClearanceCheck>, margin: f64) -> Result<Self> {
        if !margin.is_finite() {
            return Err(Error::parameter("clearance margin", margin, "a finite distance [m]"));
        }
        self.clearance = Some((check, margin));
        Ok(self)
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The task.
    pub fn task(&self) -> Task {
        self.task
    }

    /// The settings.
    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    /// Replaces the settings (checked).
    pub fn set_settings(&mut self, settings: IkSettings) -> Result<()> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// The configuration of the last solve: the selected solution when it was solved, else the
    /// configuration with the smallest error met (always within the limits and finite).
    pub fn solution(&self) -> &[f64] {
        &self.best
    }

    /// The squared joint distance of `q` to `reference` (continuous joints the shorter way).
    fn distance2(&self, q: &[f64], reference: &[f64]) -> f64 {
        (0..q.len())
            .map(|i| {
                let d = q[i] - reference[i];
                let d = if self.continuous[i] { wrap(d) } else { d };
                d * d
            })
            .sum()
    }

    /// Moves every continuous joint of `self.q` to the representation nearest the reference.
    fn unwind(&mut self) {
        let reference = match &self.selection {
            Selection::NearestRest(rest) => rest.as_slice(),
            _ => self.seed.as_slice(),
        };
        for i in 0..self.q.len() {
            if self.continuous[i] {
                self.q[i] = reference[i] + wrap(self.q[i] - reference[i]);
            }
        }
    }

    /// The selection score of the solution in `self.q` (lower is better).
    fn score(&self) -> f64 {
        match &self.selection {
            Selection::FirstFound => 0.0,
            Selection::NearestSeed => self.distance2(&self.q, &self.seed),
            Selection::NearestRest(rest) => self.distance2(&self.q, rest),
            Selection::Objective(objective) => {
                let ctx = TermContext {
                    q: &self.q,
                    frames: self.descent.frames(),
                    q_prev: &self.seed,
                    t: 0.0,
                    chain: &self.chain,
                };
                let v = objective.value(&ctx);
                if v.is_nan() { f64::INFINITY } else { v }
            }
        }
    }

    /// Solves for `target` from `seed` (one value per joint; clamped into the limits). Errors on
    /// bad input (wrong length, NaN, a target rotation that is not one); not finding a solution is
    /// the status [`IkStatus::NotFound`], not an error.
    pub fn solve(&mut self, target: &Target, seed: &[f64]) -> Result<IkResult> {
        self.chain.check_q(seed).map_err(|e| e.within("seed"))?;
        check_target(self.task, target)?;
        let start = Instant::now();
        let s = self.settings;
        let deadline = s.budget.time.map(|t| start + t);
        self.sampler.reseed(s.rng_seed);
        self.seed.copy_from_slice(seed);
        let mut kept: Option<Kept> = None;
        let mut closest =
            Kept { score: f64::INFINITY, position: f64::INFINITY, orientation: 0.0, clearance: None };
        let (mut attempts, mut iterations, mut solutions, mut rejected) = (0, 0, 0, 0);
        while attempts < s.budget.attempts {
            if attempts == 0 {
                self.q.copy_from_slice(seed);
                self.descent.clamp(&mut self.q);
            } else {
                self.sampler.fill(&self.range_lo, &self.range_hi, &mut self.q);
            }
            attempts += 1;
            let out = self.descent.run(&self.chain, target, &mut self.q, &s, deadline);
            iterations += out.iterations;
            let mut clearance = None;
            let mut accepted = out.converged;
            if out.converged {
                solutions += 1;
                self.unwind();
                if let Some((check, margin)) = &mut self.clearance {
                    clearance = check.clearance(&self.q, self.descent.frames());
                    if clearance.is_some_and(|c| c.is_nan() || c < *margin) {
                        rejected += 1;
                        accepted = false;
                    }
                }
            }
            if accepted {
                let score = self.score();
                if kept.is_none_or(|k| score < k.score) {
                    kept =
                        Some(Kept { score, position: out.position, orientation: out.orientation, clearance });
                    self.best.copy_from_slice(&self.q);
                }
                if matches!(self.selection, Selection::FirstFound) {
                    break;
                }
            } else if kept.is_none() && out.err2 < closest.score {
                closest =
                    Kept { score: out.err2, position: out.position, orientation: out.orientation, clearance };
                self.closest.copy_from_slice(&self.q);
            }
            if out.timed_out || deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
        }
        let (status, k) = match kept {
            Some(k) => (IkStatus::Solved, k),
            None => {
                self.best.copy_from_slice(&self.closest);
                (IkStatus::NotFound, closest)
            }
        };
        Ok(IkResult {
            status,
            position_error: k.position,
            orientation_error: k.orientation,
            attempts,
            iterations,
            solutions,
            rejected,
            clearance: k.clearance,
            elapsed: start.elapsed(),
        })
    }
}
