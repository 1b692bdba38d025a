//! The per-tick controller: for loops that know the target and the obstacles only at run time.
//!
//! Built once from a [`Problem`] (robot, task, objective with its obstacle constraints), the
//! [`ControllerSettings`] and the start `q₀`; then, every tick of period `dt` \[s\]:
//!
//! 1. the desired tip pose `x_d(t_k)` (base frame; position \[m\], rotation matrix) is checked — a
//!    non-finite or non-orthonormal target is refused ([`Faults::target_refused`]) and the last valid
//!    one is kept;
//! 2. the obstacle poses set since the last tick ([`Controller::set_obstacle_pose`], by index or
//!    name, optionally with a twist) are extrapolated to `t_k` with their twist for at most
//!    [`ControllerSettings::sensor_timeout`]; an older measurement is held and reported stale;
//! 3. the extended model of [`crate::inverse::extended`] is solved by [`Solver::solve`] from the extrapolated
//!    warm start of [`Settings::warm_start`] (Newton root estimates, see [`Controller`]), with
//!    Jacobian reuse if set;
//! 4. the result must lie in the tick box of [`super::limits`] (position range, velocity and
//!    acceleration bounds). If it does, it is the command (the paper's method, untouched). If it does
//!    not, or the solve failed, the limited step of [`super::saturation`] solves the task inside the
//!    box, pulled towards the solution in the null space: the task keeps priority, the optimisation
//!    motion is what gets limited; when even that does not fit the task is scaled and the tip lags
//!    ([`Status::Lagging`]), and a target out of reach leaves the tip at the nearest reachable point
//!    ([`Status::Unreachable`]). Under acceleration (and jerk) limits a converged solution outside
//!    the box is approached by the cascade of `Controller::cascade_step` (the target's velocity
//!    and the last error in the task directions, the solution's motion in the null space, each
//!    stage within a share of the limits), then the task is corrected within the share of the box
//!    the cascade left: a position-level step over the whole box would close every gap within one
//!    tick and make the jerk-limited arm ring between opposite accelerations. The command is clamped into the box at the end, so
//!    `q_min ≤ q_k ≤ q_max` and `|q_k − q_{k−1}| ≤ v_max dt` hold for every command of an enforced
//!    controller, whatever the input.
//!
//! Every buffer is allocated in [`Controller::new`]; [`Controller::step`] allocates nothing (tested
//! in `tests/no_alloc.rs`). Its cost is bounded: at most `N_max` corrections of the extended model and
//! [`super::saturation::MAX_ITERATIONS`] limited iterations.

use crate::avoidance::obstacle::motion::Pose;
use crate::error::{Error, Result};
use crate::inverse::extended::{EvalContext, Extended, Problem};
use crate::inverse::objective::{SampleInfo, TermContext};
use crate::inverse::solver::{Report, Settings, Solver, Status, WarmStart};
use crate::inverse::task::{Target, TaskError};
use crate::kinematics::forward::{Frame, forward};
use crate::scalar::{Vec3, axis_angle, mat_mul};

use super::limits::{Bounds, LimitSettings, Limited, TickBox};
use super::saturation::{Outcome, Saturation};

pub use crate::avoidance::monitor::{Monitor, Observation};

/// The settings of a [`Controller`].
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSettings {
    /// The extended model's solver (rule, tolerance, N_max, Jacobian reuse, warm start).
    pub solver: Settings,
    /// The joint limits.
    pub limits: LimitSettings,
    /// Tick period \[s\].
    pub dt: f64,
    /// How long \[s\] an obstacle measurement is extrapolated with its twist before it is held and
    /// reported stale (default 0.1 s).
    pub sensor_timeout: f64,
}

impl ControllerSettings {
    /// `solver` and `limits` at period `dt` \[s\], sensor timeout 0.1 s.
    pub fn new(solver: Settings, limits: LimitSettings, dt: f64) -> Self {
        ControllerSettings { solver, limits, dt, sensor_timeout: 0.1 }
    }
}

/// A rigid-body velocity in the base frame: linear \[m/s\] of the obstacle frame's origin, angular
/// \[rad/s\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Linear velocity \[m/s\].
    pub linear: Vec3<f64>,
    /// Angular velocity \[rad/s\].
    pub angular: Vec3<f64>,
}

/// Input faults seen at a tick (none is an error: the tick still returns a safe command).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Faults {
    /// The target was not finite (or its rotation not orthonormal): the last valid one was used.
    pub target_refused: bool,
    /// Some obstacle's last measurement is older than the sensor timeout.
    pub obstacle_stale: bool,
    /// The monitored exact clearance is negative.
    pub collision: bool,
    /// The monitored exact self-clearance is negative.
    pub self_collision: bool,
}

impl Faults {
    /// `target_refused+obstacle_stale+…` (empty when none).
    pub fn label(self) -> String {
        let mut parts = vec![];
        for (on, name) in [
            (self.target_refused, "target_refused"),
            (self.obstacle_stale, "obstacle_stale"),
            (self.collision, "collision"),
            (self.self_collision, "self_collision"),
        ] {
            if on {
                parts.push(name);
            }
        }
        parts.join("+")
    }
}

/// What one tick did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Tick index `k ≥ 1`.
    pub k: usize,
    /// Time `t_k = k·dt` \[s\].
    pub t: f64,
    /// The outcome: the solver's status, or [`Status::Lagging`] / [`Status::Unreachable`] when the
    /// limited step could not meet the task.
    pub status: Status,
    /// The extended model's solve.
    pub report: Report,
    /// Which limits acted.
    pub limited: Limited,
    /// Tracking error of the command.
    pub error: TaskError,
    /// Exact clearance and promise gap, when monitored.
    pub observation: Observation,
    /// Input faults.
    pub faults: Faults,
    /// Number of violated constraints at the command.
    pub violated: usize,
}

#[derive(Debug, Clone)]
struct SensedObstacle {
    name: String,
    pose: Pose,
    twist: Twist,
    stamp: f64,
}

/// Solutions kept for the extrapolated warm starts (the quadratic one needs three).
const ROOTS: usize = 3;

/// The share of each joint's acceleration and jerk limits the cascade step of an accelerated
/// controller may use (the rest is left to the task correction).
const CASCADE_SHARE: f64 = 0.6;

/// Scales `x` as a whole so that `|xᵢ| ≤ share · limitᵢ` for every joint with a finite limit (its
/// direction kept); a non-finite `x` becomes 0. Returns whether `x` changed.
fn scale_within(x: &mut [f64], limit: &[f64], share: f64) -> bool {
    let mut s: f64 = 1.0;
    for (v, l) in x.iter().zip(limit) {
        if !v.is_finite() {
            x.fill(0.0);
            return true;
        }
        if l.is_finite() && v.abs() * s > share * l {
            s = share * l / v.abs();
        }
    }
    if s < 1.0 {
        x.iter_mut().for_each(|v| *v *= s);
    }
    s < 1.0
}

/// Which limit a stage of the cascade step answers to.
#[derive(Clone, Copy)]
enum CascadePart {
    Acceleration,
    Jerk,
}

/// `x ← x + s y` with the largest `s ∈ [0, 1]` that keeps `|xᵢ + s yᵢ| ≤ share · limitᵢ` where `x`
/// alone does; then `x` scaled as a whole ([`scale_within`]) if it still exceeds a limit. The task
/// part `x` has priority over the null-space part `y`. Returns whether a limit scaled anything.
fn add_within(x: &mut [f64], y: &[f64], limit: &[f64], share: f64) -> bool {
    let mut s: f64 = 1.0;
    for ((a, b), l) in x.iter().zip(y).zip(limit) {
        let cap = share * l;
        if !l.is_finite() || (a + b).abs() <= cap {
            continue;
        }
        // |a + s b| ≤ cap on s ∈ [0, 1]: the root of the side b points to (none when |a| > cap).
        let room = if *b > 0.0 { cap - a } else { cap + a };
        s = s.min(if room > 0.0 { room / b.abs() } else { 0.0 });
    }
    let s = if s.is_finite() { s.max(0.0) } else { 0.0 };
    for (a, b) in x.iter_mut().zip(y) {
        *a += s * b;
    }
    scale_within(x, limit, share) || s < 1.0
}

/// The task residual [m, rad] up to which an unconverged iterate guides the cascade step.
const NEAR_TASK: f64 = 1e-4;

/// Passes of the cascade step that add the joints the box holds to the held set.
const HOLD_PASSES: usize = 3;

/// Bisection steps of the obstacle guard (the step is pulled back to within 2⁻¹⁰ of the boundary).
const GUARD_BISECTIONS: usize = 10;

/// The per-tick controller (see the module documentation).
#[derive(Debug)]
pub struct Controller {
    problem: Problem,
    solver: Solver,
    bounds: Bounds,
    bx: TickBox,
    /// The part of the box the task correction of an accelerated controller may use.
    polish: TickBox,
    /// Joints the box holds in the cascade step.
    held: Vec<bool>,
    /// The objective's gradient at `q_{k−1}` for the evasion point.
    evade: Extended,
    /// The task residuals at `q_{k−1}` for this tick's and the last tick's target, and the
    /// least-norm steps of the cascade step.
    eps_now: [f64; 6],
    eps_last: [f64; 6],
    delta_c: Vec<f64>,
    delta_p: Vec<f64>,
    saturation: Saturation,
    dt: f64,
    timeout: f64,
    k: usize,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    qd: Vec<f64>,
    /// Backward-difference acceleration of the last command, `(q̇_k − q̇_{k−1})/dt`.
    qdd: Vec<f64>,
    /// The stages of the cascade step: velocity, acceleration, jerk (scratch).
    velocity: Vec<f64>,
    /// The cascade step's point, the reference of the task correction from it (scratch).
    approach: Vec<f64>,
    /// The task residual `‖ε‖₂` of the last command.
    last_residual: f64,
    q_solve: Vec<f64>,
    /// Newton root estimates of the last [`ROOTS`] converged solutions, tick `j` in slot `j % ROOTS`.
    roots: Vec<f64>,
    /// The offsets `e_j = q_j − r_j` of those solutions from their root estimates, same slots.
    offsets: Vec<f64>,
    work: Vec<f64>,
    /// How many of the latest ticks in a row were converged, unlimited solutions with an entry in
    /// `roots` (≤ [`ROOTS`]).
    rooted: usize,
    frames: Vec<Frame<f64>>,
    guard_frames: Vec<Frame<f64>>,
    guard_q: Vec<f64>,
    /// The segment's start of the obstacle guard (a point of the tick box).
    guard_from: Vec<f64>,
    /// Per-term `max hᵢ` at `q_{k−1}` and at a guard candidate.
    guard_h_prev: Vec<Option<f64>>,
    guard_h: Vec<Option<f64>>,
    target: Target,
    /// The target of the last tick (the one the last command was solved for).
    prev_target: Target,
    obstacles: Vec<SensedObstacle>,
    poses: Vec<Pose>,
    monitor: Option<Box<dyn Monitor>>,
}

impl Controller {
    /// A controller for `problem` starting at `q0`. Checks the settings, `q0` and the limit
    /// overrides. The initial target is the tip pose at `q0`.
    pub fn new(problem: Problem, settings: ControllerSettings, q0: &[f64]) -> Result<Self> {
        let dt = settings.dt;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::parameter("dt", dt, "a finite tick period > 0 [s]"));
        }
        if settings.sensor_timeout.is_nan() || settings.sensor_timeout < 0.0 {
            return Err(Error::parameter(
                "sensor_timeout",
                settings.sensor_timeout,
                "a duration >= 0 [s] (inf: never stale)",
            ));
        }
        let solver = Solver::new(&problem, settings.solver, q0)?;
        let bounds = Bounds::new(&problem.chain, &settings.limits)?;
        if bounds.enforce {
            bounds.check_start(q0, &problem.chain.joint_names())?;
        }
        let (n, m) = (problem.dof(), problem.task.dim());
        let n_terms = problem.objective.len();
        let mut frames = vec![Frame::default(); n + 1];
        forward(&problem.chain, q0, &mut frames);
        let target = Target { position: frames[n].p, rotation: frames[n].r };
        Ok(Controller {
            problem,
            solver,
            bounds,
            bx: TickBox::new(n),
            polish: TickBox::new(n),
            held: vec![false; n],
            evade: Extended::new(n, m),
            eps_now: [0.0; 6],
            eps_last: [0.0; 6],
            delta_c: vec![0.0; n],
            delta_p: vec![0.0; n],
            saturation: Saturation::new(n, m),
            dt,
            timeout: settings.sensor_timeout,
            k: 0,
            q: q0.to_vec(),
            q_prev: q0.to_vec(),
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            velocity: vec![0.0; n],
            approach: vec![0.0; n],
            last_residual: 0.0,
            q_solve: vec![0.0; n],
            roots: vec![0.0; ROOTS * n],
            offsets: vec![0.0; ROOTS * n],
            work: vec![0.0; n],
            rooted: 0,
            guard_frames: frames.clone(),
            guard_q: q0.to_vec(),
            guard_from: q0.to_vec(),
            guard_h_prev: vec![None; n_terms],
            guard_h: vec![None; n_terms],
            frames,
            target,
            prev_target: target,
            obstacles: vec![],
            poses: vec![],
            monitor: None,
        })
    }

    /// Registers the obstacles whose poses the loop will set, by name, with their initial poses.
    /// Obstacle constraints built with [`crate::avoidance::constraint::ObstacleConstraint::for_obstacle`] `i`
    /// (the scene does this) then use pose `i` instead of their own motion.
    pub fn with_obstacles(mut self, obstacles: impl IntoIterator<Item = (String, Pose)>) -> Self {
        self.obstacles = obstacles
            .into_iter()
            .map(|(name, pose)| SensedObstacle { name, pose, twist: Twist::default(), stamp: 0.0 })
            .collect();
        self.poses = self.obstacles.iter().map(|o| o.pose).collect();
        self
    }

    /// Registers the obstacles of a scene with their poses at `t = 0`.
    pub fn with_scene(self, scene: &crate::avoidance::scene::Scene) -> Self {
        let list: Vec<(String, Pose)> =
            scene.obstacles().iter().map(|o| (o.name.clone(), o.motion.pose(0.0))).collect();
        self.with_obstacles(list)
    }

    /// Attaches a monitor evaluated at every tick (its first observation is at `q₀`, returned).
    pub fn with_monitor(mut self, mut monitor: Box<dyn Monitor>) -> (Self, Observation) {
        let obs = monitor.observe(0.0, &self.q, &self.frames, &self.poses);
        self.monitor = Some(monitor);
        (self, obs)
    }

    /// The index of the obstacle called `name`.
    pub fn obstacle_index(&self, name: &str) -> Result<usize> {
        self.obstacles.iter().position(|o| o.name == name).ok_or_else(|| Error::NotFound {
            kind: "obstacle",
            name: name.into(),
            valid: self.obstacles.iter().map(|o| o.name.as_str()).collect::<Vec<_>>().join(", "),
        })
    }

    /// Sets obstacle `index`'s pose measured now (applied from the next tick on), optionally with its
    /// twist for extrapolation. A non-finite pose or twist, or a rotation that is not orthonormal, is
    /// refused with an error and the last valid measurement kept.
    pub fn set_obstacle_pose(&mut self, index: usize, pose: &Pose, twist: Option<&Twist>) -> Result<()> {
        let n = self.obstacles.len();
        if index >= n {
            return Err(Error::parameter("obstacle index", index, format!("an index in 0..{n}")));
        }
        let finite = pose.translation.iter().chain(pose.rotation.iter().flatten()).all(|v| v.is_finite());
        if !finite || !crate::inverse::task::proper_rotation(&pose.rotation) {
            return Err(Error::parameter(
                format!("pose of obstacle '{}'", self.obstacles[index].name),
                format!("{:?}", pose.translation),
                "a finite translation [m] and an orthonormal rotation",
            ));
        }
        let twist = twist.copied().unwrap_or_default();
        if !twist.linear.iter().chain(&twist.angular).all(|v| v.is_finite()) {
            return Err(Error::parameter(
                format!("twist of obstacle '{}'", self.obstacles[index].name),
                format!("{:?}", twist),
                "finite velocities [m/s, rad/s]",
            ));
        }
        let o = &mut self.obstacles[index];
        o.pose = *pose;
        o.twist = twist;
        o.stamp = self.k as f64 * self.dt;
        Ok(())
    }

    /// [`Controller::set_obstacle_pose`] by name.
    pub fn set_obstacle_pose_by_name(
        &mut self,
        name: &str,
        pose: &Pose,
        twist: Option<&Twist>,
    ) -> Result<()> {
        let i = self.obstacle_index(name)?;
        self.set_obstacle_pose(i, pose, twist)
    }

    /// Replaces the joint limits (checked against the chain).
    pub fn set_limits(&mut self, limits: &LimitSettings) -> Result<()> {
        self.bounds = Bounds::new(&self.problem.chain, limits)?;
        Ok(())
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The solver of the extended model.
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The resolved joint limits.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// The last command `q_k` [rad or m].
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Its velocity `(q_k − q_{k−1}) / dt` [rad/s or m/s].
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// The last command's acceleration by backward differences from rest, `(q̇_k − q̇_{k−1})/dt`.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// The frames at the last command.
    pub fn frames(&self) -> &[Frame<f64>] {
        &self.frames
    }

    /// The tick period \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Ticks done.
    pub fn ticks(&self) -> usize {
        self.k
    }

    /// The obstacle poses used at the last tick (empty when no obstacle is registered).
    pub fn obstacle_poses(&self) -> &[Pose] {
        &self.poses
    }

    /// Restarts from `q` at rest (velocity 0), keeping the tick count and the obstacles; the warm
    /// start history is cleared.
    pub fn reset(&mut self, q: &[f64]) -> Result<()> {
        self.problem.chain.check_q(q)?;
        if self.bounds.enforce {
            self.bounds.check_start(q, &self.problem.chain.joint_names())?;
        }
        self.q.copy_from_slice(q);
        self.q_prev.copy_from_slice(q);
        self.qd.fill(0.0);
        self.qdd.fill(0.0);
        self.last_residual = 0.0;
        self.rooted = 0;
        forward(&self.problem.chain, q, &mut self.frames);
        Ok(())
    }

    /// The obstacle poses at time `t`: each measurement extrapolated with its twist for at most the
    /// sensor timeout. Returns whether one is stale.
    fn update_poses(&mut self, t: f64) -> bool {
        let mut stale = false;
        for (o, p) in self.obstacles.iter().zip(self.poses.iter_mut()) {
            let age = (t - o.stamp).max(0.0);
            if age > self.timeout {
                stale = true;
            }
            let h = age.min(self.timeout);
            if !h.is_finite() || h == 0.0 {
                *p = o.pose;
                continue;
            }
            let v = &o.twist.linear;
            let w = &o.twist.angular;
            let translation: Vec3<f64> = std::array::from_fn(|a| o.pose.translation[a] + v[a] * h);
            let wn = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let rotation = if wn > 0.0 {
                let axis = [w[0] / wn, w[1] / wn, w[2] / wn];
                mat_mul(&axis_angle(&axis, wn * h), &o.pose.rotation)
            } else {
                o.pose.rotation
            };
            *p = Pose { rotation, translation };
        }
        stale
    }

    /// Replaces `self.q_solve` (= `q_{k−1}`) by the extrapolation of [`Settings::warm_start`] when the
    /// ticks it uses were converged, unlimited solutions.
    ///
    /// A solution `q_j` is accepted anywhere within ε_lim of its root, so the solutions themselves
    /// carry an error of the order of the tolerance, which `3q₁ − 3q₂ + q₃` amplifies by up to √19.
    /// The extrapolation therefore works on the Newton root estimates `r_j` of the solutions
    /// ([`Solver::root_estimate`]), with offsets `e_j = q_j − r_j`. The roots are not independent of
    /// the solutions, though: each tick's objective is anchored at the previous solution (`q_prev`
    /// of minimum displacement), so along ker J the root of tick `k` moves with `q_{k−1}`:
    /// `r_k = q_{k−1} + d_k` with a smooth increment `d_k`, while across it (the task directions) `r_k`
    /// is fixed by the path alone. Extrapolating the roots in the task directions and the increments
    /// along ker J gives, with the projector `P = I − J⁺J` at `q_{k−1}`,
    ///
    /// ```text
    /// linear:     q = 2r₁ − r₂        + P (e₁ − e₂)
    /// quadratic:  q = 3r₁ − 3r₂ + r₃  + P (e₁ − 2e₂ + e₃)
    /// ```
    ///
    /// whose error is the truncation error alone: the offsets do not feed back (extrapolating the
    /// roots alone along ker J would double them from tick to tick).
    fn extrapolate_warm_start(&mut self) -> bool {
        let mode = self.solver.settings().warm_start;
        let h = mode.history();
        if h == 0 || self.rooted < h + 1 {
            return false;
        }
        let n = self.q.len();
        let k = self.k; // the tick about to be solved
        let slot = |back: usize| (k - back) % ROOTS * n;
        let (s1, s2, s3) = (slot(1), slot(2), slot(3.min(k)));
        let (r, e) = (&self.roots, &self.offsets);
        for j in 0..n {
            let (p, d) = match mode {
                WarmStart::Previous => (self.q_solve[j], 0.0),
                WarmStart::Linear => (2.0 * r[s1 + j] - r[s2 + j], e[s1 + j] - e[s2 + j]),
                WarmStart::Quadratic => {
                    (3.0 * r[s1 + j] - 3.0 * r[s2 + j] + r[s3 + j], e[s1 + j] - 2.0 * e[s2 + j] + e[s3 + j])
                }
            };
            self.q_solve[j] = p;
            self.work[j] = d;
        }
        if self.solver.project_onto_kernel(&mut self.work) {
            for (q, d) in self.q_solve.iter_mut().zip(&self.work) {
                *q += d;
            }
        }
        true
    }

    /// The first-order prediction `q_{k−1} + Δq` with `D Δq = −v dt` (`D = ∂ε/∂q` of the last
    /// evaluation, least-norm solution) for a target moving with twist `v` (the first `m` entries:
    /// `[vx, vy, vz, ωx, ωy, ωz]` [m/s, rad/s], base frame; planar tasks read `vx, vy`).
    fn predict_with_velocity(&mut self, v: &[f64; 6]) {
        let m = self.problem.task.dim();
        let n = self.q.len();
        let d = self.solver.extended().task_jacobian();
        if v[..m].iter().any(|x| !x.is_finite()) || d.len() != m * n || d.iter().any(|x| !x.is_finite()) {
            return;
        }
        let mut a = [0.0; 36];
        for r in 0..m {
            for c in 0..m {
                a[r * 6 + c] = (0..n).map(|j| d[r + m * j] * d[c + m * j]).sum::<f64>();
            }
            a[r * 6 + r] += 1e-12;
        }
        if !super::saturation::cholesky_factor(&mut a, m) {
            return;
        }
        let mut rhs = [0.0; 6];
        for r in 0..m {
            rhs[r] = -v[r] * self.dt;
        }
        super::saturation::cholesky_apply(&a, m, &mut rhs);
        for j in 0..n {
            self.q_solve[j] += (0..m).map(|r| d[r + m * j] * rhs[r]).sum::<f64>();
        }
    }

    /// Records the root estimate of tick `k`'s converged solution `q_solve` and the offset of the
    /// command from it (`e_k = q_k − r_k`: tolerance-sized for an unlimited command, the limits'
    /// correction for a limited one) for the extrapolated warm starts; a tick without a converged
    /// solution clears the history.
    fn record_root(&mut self, k: usize, usable: bool) {
        if self.solver.settings().warm_start.history() == 0 {
            return;
        }
        if !usable {
            self.rooted = 0;
            return;
        }
        let n = self.q.len();
        let at = k % ROOTS * n..(k % ROOTS + 1) * n;
        self.solver.root_estimate(&self.q_solve, &mut self.roots[at.clone()]);
        for ((e, q), r) in self.offsets[at.clone()].iter_mut().zip(&self.q).zip(&self.roots[at]) {
            *e = q - r;
        }
        self.rooted = (self.rooted + 1).min(ROOTS);
    }

    /// The step towards the extended model's solution `q*` under acceleration limits, into `self.q`
    /// (then clamped into the box): the jerk-coast point `c = q_{k−1} + q̇_{k−1} dt + q̈_{k−1} dt²`
    /// (the arm keeps its acceleration) plus a jerk `j` from a cascade that steers the arm's
    /// velocity. With `P = I − D⁺D` the projector onto ker D at the velocity-coast point
    /// `q_{k−1} + q̇_{k−1} dt` (where the arm's velocity applies next: not at the solution, which may
    /// have run off along a curved self-motion manifold whose task directions differ) and
    /// `Δ_j = −D⁺ ε(q_{k−1}; x_d,j)` the least-norm step that removes the task residual at the arm
    /// for the target of tick `j`,
    ///
    /// ```text
    /// v*_N = P (q* − q_{k−1}) / dt                            null space: the solution's motion
    /// v*_T = (Δ_k − Δ_{k−1}) / dt + b Δ_{k−1} / T_p           task: the target's velocity, and the
    ///                                                         last command's error closed in T_p
    /// a*   = (v*_T + s v*_N − q̇_{k−1}) / T_v                 the velocity approached in T_v
    /// j    = (a* − q̈_{k−1}) / dt
    /// q    = c + j dt³
    /// ```
    ///
    /// with `T_v = max(2 A/J, 2 dt)` (the acceleration ramps down as the velocity arrives without
    /// touching the jerk limit), `T_p = 4 T_v` (a critically damped approach: `ζ = ½ √(T_p/T_v) =
    /// 1`) and `b ≤ 1` the common factor that keeps the gap's velocity below every joint's braking
    /// velocity `√(s_c A |Δ|)`. Along ker D the minimum-displacement solution is anchored at the arm,
    /// so `q* − q_{k−1}` is a velocity there, not a gap. The velocity, acceleration and jerk stages
    /// each scale the null-space part first (`s`, the task keeps priority), then the whole, so that
    /// every joint stays within its velocity limit and within `s_c` = [`CASCADE_SHARE`] of its
    /// acceleration and jerk limits; the rest of the box is left to the task correction that
    /// follows. A joint the box would move (a position limit, braking) is held and the pass is
    /// repeated with it out of the null space (`D` without its column: saturation in the null space).
    /// Returns the limits that scaled a stage or held a joint.
    fn cascade_step(&mut self) -> Limited {
        let n = self.q.len();
        let dt = self.dt;
        let mut horizon = 2.0 * dt;
        for i in 0..n {
            let (a, j) = (self.bounds.acceleration[i], self.bounds.jerk[i]);
            if a.is_finite() && j.is_finite() && j > 0.0 {
                horizon = horizon.max(2.0 * a / j);
            }
        }
        let gap_time = 4.0 * horizon;
        // Joints the box holds leave the null space (saturation in the null space): the others
        // carry the null-space motion along ker D_W, and the task correction takes them over.
        self.held.fill(false);
        let coast = self.saturation.residual_at(&self.problem, &self.target, &self.q_prev, &mut self.eps_now)
            && self.saturation.residual_again(&self.problem, &self.prev_target, &mut self.eps_last);
        for i in 0..n {
            self.approach[i] = self.q_prev[i] + self.qd[i] * dt;
        }
        let mut kernel = coast && self.saturation.kernel_at(&self.problem, &self.target, &self.approach);
        let mut scaled = Limited::default();
        for _ in 0..HOLD_PASSES {
            scaled = self.cascade_pass(kernel, horizon, gap_time);
            let mut more = false;
            for i in 0..n {
                if !self.held[i] && (self.q[i] < self.bx.lo[i] || self.q[i] > self.bx.hi[i]) {
                    self.held[i] = true;
                    more = true;
                }
            }
            if !more || !kernel {
                break;
            }
            kernel = self.saturation.hold_in_kernel(&self.held);
        }
        scaled.union(self.bx.clamp(&mut self.q))
    }

    /// One pass of [`Controller::cascade_step`] with the kernel projector prepared (`kernel`).
    fn cascade_pass(&mut self, kernel: bool, horizon: f64, gap_time: f64) -> Limited {
        let n = self.q.len();
        let dt = self.dt;
        // work ← v*_N = P (q* − q_{k−1}) / dt.
        for i in 0..n {
            self.work[i] = self.q_solve[i] - self.q_prev[i];
        }
        if !(kernel && self.saturation.project(&mut self.work)) {
            self.work.fill(0.0);
        }
        // velocity ← v*_T = (Δ_k − Δ_{k−1})/dt + b Δ_{k−1}/T_p, with Δ_j the least-norm step (the
        // Jacobian of the coast point) that removes the residual at q_{k−1} for the target of tick
        // j: their difference maps the target's velocity (matched), Δ_{k−1} is the last command's
        // own error (closed in T_p).
        let eps_p = self.eps_last;
        self.saturation.least_norm_step(&self.eps_now, &mut self.delta_c);
        self.saturation.least_norm_step(&eps_p, &mut self.delta_p);
        // The gap's velocity is at most the braking velocity √(2 (s A / 2) |Δ|) of every joint (a
        // common factor: the direction is kept), so that a large gap is closed without overshoot.
        let mut brake: f64 = 1.0;
        for i in 0..n {
            let (a, g) = (self.bounds.acceleration[i], self.delta_p[i].abs());
            if a.is_finite() && g > 0.0 {
                brake = brake.min((CASCADE_SHARE * a * g).sqrt() / (g / gap_time));
            }
        }
        for i in 0..n {
            self.velocity[i] = (self.delta_c[i] - self.delta_p[i]) / dt + brake * self.delta_p[i] / gap_time;
            self.work[i] /= dt;
        }
        let velocity = add_within(&mut self.velocity, &self.work, &self.bounds.velocity, 1.0);
        // a* = (v* − q̇)/T_v: its task and null-space parts, the null-space part scaled first.
        for i in 0..n {
            self.work[i] = (self.velocity[i] - self.qd[i]) / horizon;
        }
        let acceleration = self.split_into(CascadePart::Acceleration, kernel);
        // j = (a* − q̈)/dt, likewise.
        for i in 0..n {
            self.work[i] = (self.velocity[i] - self.qdd[i]) / dt;
        }
        let jerk = self.split_into(CascadePart::Jerk, kernel);
        for i in 0..n {
            let c = self.q_prev[i] + self.qd[i] * dt + self.qdd[i] * dt * dt;
            let step = self.velocity[i] * dt * dt * dt;
            self.q[i] = c + if step.is_finite() { step } else { 0.0 };
        }
        Limited { velocity, acceleration, jerk, ..Limited::default() }
    }

    /// Splits `self.work` into its task part (into `self.velocity`) and its null-space part, and
    /// recombines them with the null-space part scaled first so that every joint stays within
    /// [`CASCADE_SHARE`] of its `part` limit (`self.velocity` leaves as the result).
    fn split_into(&mut self, part: CascadePart, kernel: bool) -> bool {
        self.velocity.copy_from_slice(&self.work);
        if kernel && self.saturation.project(&mut self.work) {
            for (v, w) in self.velocity.iter_mut().zip(&self.work) {
                *v -= w;
            }
        } else {
            self.work.fill(0.0);
        }
        let limit = match part {
            CascadePart::Acceleration => &self.bounds.acceleration,
            CascadePart::Jerk => &self.bounds.jerk,
        };
        add_within(&mut self.velocity, &self.work, limit, CASCADE_SHARE)
    }

    /// The evasion point into `self.q_solve` when the extended model found no solution while the arm
    /// is inside a constraint's margin (a barrier's optimality rows cannot vanish there, and Newton's
    /// iterates need not stay near the task): `q_{k−1} − s P ∇φ(q_{k−1}) dt`, the objective's descent
    /// along ker D at the arm (dominated by the violated barrier, so away from the obstacle), with
    /// `s` the factor that moves the fastest joint at its velocity limit (1 rad/s without one). The
    /// cascade step then follows it within the limits: the arm evades instead of freezing. Returns
    /// `false` when there is no such point (no violated term, a non-finite gradient, no projector).
    fn evasion_point(&mut self, target: &Target, t: f64) -> bool {
        self.guard_q.copy_from_slice(&self.q_prev);
        self.h_terms(t, true);
        if !self.guard_h_prev.iter().flatten().any(|h| *h >= 0.0) {
            return false;
        }
        self.evade.set_derivatives(self.solver.extended().derivatives());
        let ctx = EvalContext { target, q_prev: &self.q_prev, t };
        self.evade.first_order(&self.problem, &ctx, &self.q_prev);
        self.work.copy_from_slice(self.evade.gradient());
        if self.work.iter().any(|g| !g.is_finite())
            || !self.saturation.kernel_at(&self.problem, target, &self.q_prev)
            || !self.saturation.project(&mut self.work)
        {
            return false;
        }
        let mut speed: f64 = 0.0;
        for (g, v) in self.work.iter().zip(&self.bounds.velocity) {
            speed = speed.max(g.abs() / if v.is_finite() { *v } else { 1.0 });
        }
        if !(speed > 0.0 && speed.is_finite()) {
            return false;
        }
        for i in 0..self.q.len() {
            self.q_solve[i] = self.q_prev[i] - self.work[i] / speed * self.dt;
        }
        true
    }

    /// Each term's `max hᵢ` at `guard_q` into `out` (frames into `self.guard_frames`).
    fn h_terms(&mut self, t: f64, prev: bool) {
        forward(&self.problem.chain, &self.guard_q, &mut self.guard_frames);
        let ctx = TermContext {
            q: &self.guard_q,
            frames: &self.guard_frames,
            q_prev: &self.q_prev,
            t,
            chain: &self.problem.chain,
        };
        let out = if prev { &mut self.guard_h_prev } else { &mut self.guard_h };
        self.problem.objective.check_terms(&ctx, out);
    }

    /// Whether `guard_q` is allowed: no constraint term deeper in its margin than at `q_{k−1}`
    /// (`max hᵢ ≤ max(0, max hᵢ(q_{k−1}))`, term by term, each in its own units).
    fn guard_allows(&mut self, t: f64) -> bool {
        self.h_terms(t, false);
        self.guard_h.iter().zip(&self.guard_h_prev).all(|(h, p)| match (h, p) {
            (Some(h), Some(p)) => *h <= p.max(0.0),
            _ => true,
        })
    }

    /// The obstacle guard of a limited command: the limited step solves the task within the box but
    /// knows nothing of the obstacles, so a command that would take the arm further into a
    /// constraint term's margin than `q_{k−1}` is (see [`Controller::guard_allows`], with the
    /// obstacles where they are now) is pulled back towards the box point nearest `q_{k−1}` (the
    /// hardest braking the limits allow), along the segment between the two (bisection). The segment
    /// lies in the (convex) tick box, so the pulled-back command obeys every limit. Obstacle clearance
    /// then has priority over the task; returns whether the command was pulled back.
    fn guard_obstacles(&mut self, t: f64) -> bool {
        if self.problem.objective.is_empty() {
            return false;
        }
        self.guard_q.copy_from_slice(&self.q_prev);
        self.h_terms(t, true);
        if self.guard_h_prev.iter().all(|h| h.is_none()) {
            return false;
        }
        self.guard_q.copy_from_slice(&self.q);
        if self.guard_allows(t) {
            return false;
        }
        self.guard_from.copy_from_slice(&self.q_prev);
        self.bx.clamp(&mut self.guard_from);
        // Bisection on α ∈ [0, 1] along guard_from → q: α = 1 is not allowed. When the braking
        // point itself is not allowed either (the arm cannot stop outside the margin within one
        // tick), the command brakes.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..GUARD_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            for i in 0..self.q.len() {
                self.guard_q[i] = self.guard_from[i] + mid * (self.q[i] - self.guard_from[i]);
            }
            if self.guard_allows(t) { lo = mid } else { hi = mid }
        }
        for i in 0..self.q.len() {
            self.q[i] = self.guard_from[i] + lo * (self.q[i] - self.guard_from[i]);
        }
        // The convex combination of two box points is in the box up to rounding: clamp it.
        self.bx.clamp(&mut self.q);
        true
    }

    /// One tick towards `target` (see the module documentation); the command is [`Controller::q`].
    pub fn step(&mut self, target: &Target) -> Tick {
        self.step_with_velocity(target, None)
    }

    /// [`Controller::step`] with the target's twist `velocity = [vx, vy, vz, ωx, ωy, ωz]` [m/s,
    /// rad/s] (base frame) when the loop knows it: whenever the extrapolated warm start has no
    /// history (the first ticks, after a tick without a converged solution, or with
    /// [`WarmStart::Previous`]), the first iterate is the first-order prediction
    /// `q_{k−1} + Δq`, `D Δq = −v dt`, instead of `q_{k−1}`. The equations solved and the stopping
    /// test are unchanged; only the number of corrections is.
    pub fn step_with_velocity(&mut self, target: &Target, velocity: Option<&[f64; 6]>) -> Tick {
        let mut faults = Faults::default();
        if target.is_valid() {
            self.target = *target;
        } else {
            faults.target_refused = true;
        }
        let target = self.target;
        self.k += 1;
        let k = self.k;
        let t = k as f64 * self.dt;
        faults.obstacle_stale = self.update_poses(t);
        self.q_prev.copy_from_slice(&self.q);
        self.bounds.tick_box(&self.q_prev, &self.qd, &self.qdd, self.dt, &mut self.bx);
        self.q_solve.copy_from_slice(&self.q);
        if !self.extrapolate_warm_start() {
            if let Some(v) = velocity {
                self.predict_with_velocity(v);
            }
        }
        let sample = SampleInfo { k, t, q_prev: &self.q_prev, obstacles: &self.poses };
        let report = self.solver.solve(&mut self.problem, &target, &sample, &mut self.q_solve);
        let solved = report.status == Status::Converged && self.q_solve.iter().all(|v| v.is_finite());
        let mut status = report.status;
        let mut limited = Limited::default();
        let unlimited = !self.bounds.enforce || (solved && self.bx.contains(&self.q_solve));
        if unlimited {
            if self.q_solve.iter().all(|v| v.is_finite()) {
                self.q.copy_from_slice(&self.q_solve);
            }
            self.last_residual = report.residual;
        } else {
            // The limited step from q_{k−1}, pulled towards the solution in the null space. Without a
            // converged solution, the inversion-free rule's iterate at N_max still guides the
            // null-space motion when it lowered ‖ε‖ (its steps are small descent steps); Newton's
            // unconverged iterates can be anywhere (a target out of reach) and do not.
            let progressed = report.status == Status::IterationLimit
                && self.solver.settings().rule == crate::inverse::solver::Rule::InversionFree
                && report.residual < report.initial_residual
                && self.q_solve.iter().all(|v| v.is_finite());
            // The limited step starts from q_{k−1} (clamped into the box) or, with acceleration limits,
            // where the arm coasts to (q_{k−1} + q̇_{k−1} dt, at zero acceleration): the box is
            // centred there.
            let accelerated = self.bounds.acceleration.iter().any(|a| a.is_finite());
            for i in 0..self.q.len() {
                self.q[i] = self.q_prev[i] + if accelerated { self.qd[i] * self.dt } else { 0.0 };
            }
            let eps = self.solver.settings().eps_lim;
            // Inside a barrier's margin the optimality rows cannot vanish and the solve stops
            // unconverged; an iterate that still meets the task to NEAR_TASK carries the avoidance
            // motion the barrier asks for, and the cascade follows its null-space part.
            let guided = solved
                || (matches!(report.status, Status::IterationLimit | Status::Stalled)
                    && self.q_solve.iter().all(|v| v.is_finite())
                    && self.saturation.residual_at(&self.problem, &target, &self.q_solve, &mut self.eps_now)
                    && self.eps_now[..self.problem.task.dim()].iter().map(|e| e * e).sum::<f64>().sqrt()
                        <= NEAR_TASK);
            // No solution inside a margin: the evasion point guides instead (both the cascade and
            // the limited step).
            let evading = !guided && !progressed && self.evasion_point(&target, t);
            let guided = guided || evading;
            let out = if guided && accelerated {
                // Under acceleration limits: the braking-curve approach to the solution; when that
                // misses the task, the limited step from it, pulled towards it in the null space
                // (the task keeps priority, the secondary motion is what gets limited).
                let held = self.cascade_step();
                // The task correction from the cascade's point, within the share of the box the
                // cascade left (a correction over the whole box would close a gap within one tick
                // and make the jerk-limited arm ring between opposite accelerations), or within the
                // whole box when the box held a joint of the cascade's point (the other joints then
                // take over its share of the task).
                let share = if self.held.iter().any(|h| *h) { 1.0 } else { 1.0 - CASCADE_SHARE };
                for i in 0..self.q.len() {
                    let half = share * 0.5 * (self.bx.hi[i] - self.bx.lo[i]);
                    self.polish.lo[i] = self.bx.lo[i].max(self.q[i] - half);
                    self.polish.hi[i] = self.bx.hi[i].min(self.q[i] + half);
                }
                self.approach.copy_from_slice(&self.q);
                let out = self.saturation.solve(
                    &self.problem,
                    &target,
                    &self.polish,
                    Some(&self.approach),
                    eps,
                    &mut self.q,
                );
                // The limits that hold the command: those that held the cascade's point, and the real
                // box's sides the result lies on (the clamp below).
                Outcome {
                    limited: held.union(Limited { scaled: out.limited.scaled, ..Limited::default() }),
                    ..out
                }
            } else {
                let reference = if solved || progressed || evading { Some(&self.q_solve[..]) } else { None };
                self.saturation.solve(&self.problem, &target, &self.bx, reference, eps, &mut self.q)
            };
            limited = out.limited;
            self.last_residual = out.residual;
            if !out.met {
                // A solution exists but the limits keep the command from it: lagging. Newton found no
                // solution within N_max corrections: unreachable (the tip still moves towards the
                // target). A singular, stalled or non-finite solve keeps its own cause.
                status = match report.status {
                    Status::Converged => Status::Lagging,
                    Status::IterationLimit => Status::Unreachable,
                    other => other,
                };
            }
            limited = limited.union(self.bx.clamp(&mut self.q));
            if self.guard_obstacles(t) {
                limited.obstacle = true;
                if status == Status::Converged {
                    status = Status::Lagging;
                }
            }
            if self.bx.infeasible {
                limited.acceleration = true;
            }
        }
        self.record_root(k, solved);
        for i in 0..self.q.len() {
            let qd = (self.q[i] - self.q_prev[i]) / self.dt;
            self.qdd[i] = (qd - self.qd[i]) / self.dt;
            self.qd[i] = qd;
        }
        let n = self.problem.dof();
        match self.solver.extended().frames_at(&self.problem.chain, &self.q) {
            Some(f) => self.frames.copy_from_slice(f),
            None => forward(&self.problem.chain, &self.q, &mut self.frames),
        }
        self.prev_target = target;
        let error = self.problem.task.error(&target, &self.frames[n]);
        let check = self.problem.objective.check(&TermContext {
            q: &self.q,
            frames: &self.frames,
            q_prev: &self.q_prev,
            t,
            chain: &self.problem.chain,
        });
        let observation = match self.monitor.as_mut() {
            Some(m) => m.observe(t, &self.q, &self.frames, &self.poses),
            None => Observation::default(),
        };
        faults.collision = observation.clearance.is_some_and(|c| c < 0.0);
        faults.self_collision = observation.self_clearance.is_some_and(|c| c < 0.0);
        // Inside an obstacle's margin the barrier's optimality rows cannot vanish: name that cause
        // rather than the solver's symptom (stalled, iteration limit).
        if check.violated > 0
            && matches!(status, Status::Stalled | Status::IterationLimit | Status::Unreachable)
        {
            status = Status::Obstructed;
        }
        if faults.target_refused {
            status = Status::TargetRefused;
        }
        Tick { k, t, status, report, limited, error, observation, faults, violated: check.violated }
    }
}
