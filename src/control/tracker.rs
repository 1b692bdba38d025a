//! Path tracking: a driver over the per-tick [`Controller`] that feeds it the samples of a path and
//! records what happened.
//!
//! Sample `k = 0` is the initial configuration `q₀` (not solved); samples `k = 1 … K` are solved at
//! `t_k = k·dt`. Per sample the record holds `t`, `q`, `x_d`, the reached `x`, the iterations, `‖ε‖`,
//! the [`Status`], which limits acted, and, when a [`Monitor`] is attached, the exact clearance. All
//! buffers are reserved in [`Tracker::new`]; [`Tracker::step`] allocates nothing. Obstacles follow the
//! motions their constraints were built with (a loop with measured poses uses the [`Controller`]
//! directly).

use std::time::Instant;

use crate::control::path::Path;
use crate::control::{Bounds, Controller, ControllerSettings, Faults, LimitSettings, Limited};
pub use crate::control::{Monitor, Observation};
use crate::error::{Error, Result};
use crate::inverse::extended::Problem;
use crate::inverse::solver::{Report, Settings, Solver, Status};
use crate::inverse::task::{Target, Task, TaskError, continuous_rotation_vector, orientation_error};
use crate::scalar::{IDENTITY, Mat3};

/// One sample's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Index `k`.
    pub k: usize,
    /// Time `t_k = k·dt` \[s\].
    pub t: f64,
    /// The solve (`None` for the initial sample); its `status` is the tick's outcome: the solver's
    /// status, or [`Status::Lagging`] / [`Status::Unreachable`] when the limits kept the task from
    /// being met.
    pub report: Option<Report>,
    /// Which limits acted.
    pub limited: Limited,
    /// Input faults.
    pub faults: Faults,
    /// Tracking error of the solution.
    pub error: TaskError,
    /// Exact clearance and promise gap, when monitored.
    pub observation: Observation,
    /// Number of violated constraints at the solution.
    pub violated: usize,
    /// Wall time of the tick \[µs\].
    pub micros: f64,
}

/// The recorded run.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// Degrees of freedom.
    pub n: usize,
    /// Coordinates per `x` entry: 2 (planar), 3 (position), 6 (pose: position and rotation vector).
    pub m: usize,
    /// Sample period \[s\].
    pub dt: f64,
    /// Samples per lap for cyclic paths.
    pub lap: Option<usize>,
    /// Per-sample records, `k = 0 … K`.
    pub samples: Vec<Sample>,
    /// Joint vectors, `(K + 1) × n`, row `k` at `[k·n ..]`.
    pub q: Vec<f64>,
    /// Desired coordinates, `(K + 1) × m`.
    pub xd: Vec<f64>,
    /// Reached coordinates, `(K + 1) × m`.
    pub x: Vec<f64>,
    /// The joint limits of the run (enforced or only measured).
    pub bounds: Bounds,
}

impl Trajectory {
    /// The joint vector of sample `k`.
    pub fn q(&self, k: usize) -> &[f64] {
        &self.q[k * self.n..(k + 1) * self.n]
    }

    /// The joint velocity `(q_k − q_{k−1}) / dt` of sample `k` (zero at `k = 0`), joint `i`.
    pub fn qd(&self, k: usize, i: usize) -> f64 {
        if k == 0 { 0.0 } else { (self.q[k * self.n + i] - self.q[(k - 1) * self.n + i]) / self.dt }
    }

    /// The joint acceleration `(q̇_k − q̇_{k−1}) / dt` of sample `k` by backward differences from rest
    /// (zero at `k = 0`), joint `i`.
    pub fn qdd(&self, k: usize, i: usize) -> f64 {
        if k == 0 { 0.0 } else { (self.qd(k, i) - self.qd(k - 1, i)) / self.dt }
    }

    /// The joint jerk `(q̈_k − q̈_{k−1}) / dt` of sample `k` by backward differences from rest (zero at
    /// `k = 0`), joint `i`.
    pub fn qddd(&self, k: usize, i: usize) -> f64 {
        if k == 0 { 0.0 } else { (self.qdd(k, i) - self.qdd(k - 1, i)) / self.dt }
    }

    /// Number of solved samples `K`.
    pub fn solved(&self) -> usize {
        self.samples.len().saturating_sub(1)
    }
}

/// Runs a path: the controller, the path and the recording.
#[derive(Debug)]
pub struct Tracker {
    controller: Controller,
    path: Path,
    dt: f64,
    rotation: Mat3<f64>,
    k: usize,
    total: usize,
    traj: Trajectory,
}

impl Tracker {
    /// Prepares a run from `q0` at period `dt` \[s\], with the joint limits enforced
    /// ([`LimitSettings::default`]; see [`Tracker::with_limits`]). For pose tasks the orientation
    /// target is the path's ([`Path::rotation`]) when it prescribes one, otherwise `rotation`, or the
    /// initial tip orientation when `None`.
    pub fn new(
        problem: Problem,
        settings: Settings,
        path: Path,
        dt: f64,
        q0: &[f64],
        rotation: Option<Mat3<f64>>,
    ) -> Result<Self> {
        Self::with_settings(
            problem,
            ControllerSettings::new(settings, LimitSettings::default(), dt),
            path,
            q0,
            rotation,
        )
    }

    /// [`Tracker::new`] with the controller's whole settings (solver, limits, period): the limits
    /// are checked against the robot and the start once, as given.
    pub fn with_settings(
        problem: Problem,
        settings: ControllerSettings,
        path: Path,
        q0: &[f64],
        rotation: Option<Mat3<f64>>,
    ) -> Result<Self> {
        let dt = settings.dt;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::parameter("dt", dt, "a finite sample period > 0 [s]"));
        }
        path.validate()?;
        let controller = Controller::new(problem, settings, q0)?;
        let n = controller.problem().dof();
        let frames = controller.frames();
        let rotation = rotation.unwrap_or(frames[n].r);
        let total = path.samples(dt);
        let task = controller.problem().task;
        let m = task.dim();
        let cap = total + 1;
        let mut traj = Trajectory {
            n,
            m,
            dt,
            lap: path.lap_samples(dt),
            samples: Vec::with_capacity(cap),
            q: Vec::with_capacity(cap * n),
            xd: Vec::with_capacity(cap * m),
            x: Vec::with_capacity(cap * m),
            bounds: controller.bounds().clone(),
        };
        let target =
            Target { position: path.position(0, dt), rotation: path.rotation(0, dt).unwrap_or(rotation) };
        let error = task.error(&target, &frames[n]);
        traj.q.extend_from_slice(q0);
        push_coords(&mut traj.xd, task, &target.position, &target.rotation);
        push_coords(&mut traj.x, task, &frames[n].p, &frames[n].r);
        traj.samples.push(Sample {
            k: 0,
            t: 0.0,
            report: None,
            limited: Limited::default(),
            faults: Faults::default(),
            error,
            observation: Observation::default(),
            violated: 0,
            micros: 0.0,
        });
        Ok(Tracker { controller, path, dt, rotation, k: 0, total, traj })
    }

    /// Replaces the joint limits (e.g. [`LimitSettings::unenforced`] for the paper's method).
    pub fn with_limits(mut self, limits: &LimitSettings) -> Result<Self> {
        self.controller.set_limits(limits)?;
        self.traj.bounds = self.controller.bounds().clone();
        Ok(self)
    }

    /// Attaches a monitor evaluated at every sample (including `k = 0`).
    pub fn with_monitor(mut self, monitor: Box<dyn Monitor>) -> Self {
        let (controller, obs) = self.controller.with_monitor(monitor);
        self.controller = controller;
        self.traj.samples[0].observation = obs;
        self
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem {
        self.controller.problem()
    }

    /// The solver.
    pub fn solver(&self) -> &Solver {
        self.controller.solver()
    }

    /// The controller the tracker drives.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The current configuration.
    pub fn q(&self) -> &[f64] {
        self.controller.q()
    }

    /// Number of samples to solve, `K`.
    pub fn len(&self) -> usize {
        self.total
    }

    /// Whether the path has no sample to solve.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Solves the next sample; `None` when the path is done.
    pub fn step(&mut self) -> Option<Sample> {
        if self.k >= self.total {
            return None;
        }
        self.k += 1;
        let k = self.k;
        let target = Target {
            position: self.path.position(k, self.dt),
            rotation: self.path.rotation(k, self.dt).unwrap_or(self.rotation),
        };
        let start = Instant::now();
        let tick = self.controller.step(&target);
        let micros = start.elapsed().as_secs_f64() * 1e6;
        let report = Report { status: tick.status, ..tick.report };
        let rec = Sample {
            k,
            t: tick.t,
            report: Some(report),
            limited: tick.limited,
            faults: tick.faults,
            error: tick.error,
            observation: tick.observation,
            violated: tick.violated,
            micros,
        };
        let task = self.controller.problem().task;
        let n = self.traj.n;
        let tip = self.controller.frames()[n];
        self.traj.q.extend_from_slice(self.controller.q());
        push_coords(&mut self.traj.xd, task, &target.position, &target.rotation);
        push_coords(&mut self.traj.x, task, &tip.p, &tip.r);
        self.traj.samples.push(rec);
        Some(rec)
    }

    /// Solves every remaining sample and returns the record.
    pub fn run(mut self) -> Trajectory {
        while self.step().is_some() {}
        self.traj
    }

    /// The record so far.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }
}

fn push_coords(out: &mut Vec<f64>, task: Task, p: &[f64; 3], r: &Mat3<f64>) {
    match task {
        Task::Planar => out.extend_from_slice(&p[..2]),
        Task::Position => out.extend_from_slice(p),
        Task::Pose => {
            // Rotation vector of r itself, log(r · Iᵀ), taken continuous with the previous row's
            // (equivalent vectors differ by 2π along the axis).
            let e = orientation_error(r, &IDENTITY);
            let e = match out.len() {
                len if len >= 6 => continuous_rotation_vector(&[out[len - 3], out[len - 2], out[len - 1]], e),
                _ => e,
            };
            out.extend_from_slice(p);
            out.extend_from_slice(&e);
        }
    }
}

impl Sample {
    /// The solver status (`None` for the initial sample).
    pub fn status(&self) -> Option<Status> {
        self.report.map(|r| r.status)
    }
}
