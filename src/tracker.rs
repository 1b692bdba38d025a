//! Path tracking: solve every sample of a path, each warm-started from the previous solution, and
//! record what happened.
//!
//! Sample `k = 0` is the initial configuration `q₀` (not solved); samples `k = 1 … K` are solved at
//! `t_k = k·dt`. Per sample the record holds `t`, `q`, `x_d`, the reached `x`, the iterations, `‖ε‖`,
//! the [`Status`], and, when a [`Monitor`] is attached, the exact clearance. All buffers are reserved in
//! [`Tracker::new`]; [`Tracker::step`] allocates nothing.

use std::time::Instant;

use crate::error::{Error, Result};
use crate::extended::Problem;
use crate::kinematics::{Frame, forward};
use crate::objective::{SampleInfo, TermContext};
use crate::path::Path;
use crate::scalar::{IDENTITY, Mat3};
use crate::solver::{Report, Settings, Solver, Status, WarmStart};
use crate::task::{Target, Task, TaskError, orientation_error};

/// Something evaluated at every solved sample on the solution's frames, e.g. the exact clearance.
pub trait Monitor: Send + std::fmt::Debug {
    /// The clearance [m] (negative: penetration) at time `t` for the arm whose frames are given, and the
    /// largest gap between what the constraints promised and what the exact distance delivered (`None`
    /// when not measured).
    fn observe(&mut self, t: f64, q: &[f64], frames: &[Frame<f64>]) -> Observation;
}

/// What a [`Monitor`] measured at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Exact clearance [m] between the link capsules and the obstacles (negative: penetration depth).
    pub clearance: Option<f64>,
    /// Largest shortfall [m] of the exact clearance below the margin the constraints claim to keep, over
    /// the constraints that are satisfied (`h ≤ 0`); positive means the pseudo-distance over-promised.
    pub promise_gap: Option<f64>,
}

/// One sample's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Index `k`.
    pub k: usize,
    /// Time `t_k = k·dt` [s].
    pub t: f64,
    /// The solver's report (`None` for the initial sample).
    pub report: Option<Report>,
    /// Tracking error of the solution.
    pub error: TaskError,
    /// Exact clearance and promise gap, when monitored.
    pub observation: Observation,
    /// Number of violated constraints at the solution.
    pub violated: usize,
    /// Wall time of the solve [µs].
    pub micros: f64,
}

/// The recorded run.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// Degrees of freedom.
    pub n: usize,
    /// Coordinates per `x` entry: 2 (planar), 3 (position), 6 (pose: position and rotation vector).
    pub m: usize,
    /// Sample period [s].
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
}

impl Trajectory {
    /// The joint vector of sample `k`.
    pub fn q(&self, k: usize) -> &[f64] {
        &self.q[k * self.n..(k + 1) * self.n]
    }

    /// Number of solved samples `K`.
    pub fn solved(&self) -> usize {
        self.samples.len().saturating_sub(1)
    }
}

/// Runs a path: the problem, its solver, the path and the recording.
#[derive(Debug)]
pub struct Tracker {
    problem: Problem,
    solver: Solver,
    path: Path,
    dt: f64,
    rotation: Mat3<f64>,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    frames: Vec<Frame<f64>>,
    k: usize,
    total: usize,
    monitor: Option<Box<dyn Monitor>>,
    traj: Trajectory,
}

impl Tracker {
    /// Prepares a run from `q0` at period `dt` [s]. For pose tasks the orientation target is `rotation`,
    /// or the initial tip orientation when `None`.
    pub fn new(
        problem: Problem,
        settings: Settings,
        path: Path,
        dt: f64,
        q0: &[f64],
        rotation: Option<Mat3<f64>>,
    ) -> Result<Self> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::parameter("dt", dt, "a finite sample period > 0 [s]"));
        }
        path.validate()?;
        let solver = Solver::new(&problem, settings, q0)?;
        let n = problem.dof();
        let mut frames = vec![Frame::default(); n + 1];
        forward(&problem.chain, q0, &mut frames);
        let rotation = rotation.unwrap_or(frames[n].r);
        let total = path.samples(dt);
        let m = problem.task.dim();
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
        };
        let target = Target { position: path.position(0, dt), rotation };
        let error = problem.task.error(&target, &frames[n]);
        traj.q.extend_from_slice(q0);
        push_coords(&mut traj.xd, problem.task, &target.position, &target.rotation);
        push_coords(&mut traj.x, problem.task, &frames[n].p, &frames[n].r);
        traj.samples.push(Sample {
            k: 0,
            t: 0.0,
            report: None,
            error,
            observation: Observation::default(),
            violated: 0,
            micros: 0.0,
        });
        Ok(Tracker {
            problem,
            solver,
            path,
            dt,
            rotation,
            q: q0.to_vec(),
            q_prev: q0.to_vec(),
            frames,
            k: 0,
            total,
            monitor: None,
            traj,
        })
    }

    /// Attaches a monitor evaluated at every sample (including `k = 0`).
    pub fn with_monitor(mut self, mut monitor: Box<dyn Monitor>) -> Self {
        let obs = monitor.observe(0.0, &self.q, &self.frames);
        self.traj.samples[0].observation = obs;
        self.monitor = Some(monitor);
        self
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The solver.
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The current configuration.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Number of samples to solve, `K`.
    pub fn len(&self) -> usize {
        self.total
    }

    /// Whether the path has no sample to solve.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Replaces `self.q` (= `q_{k−1}`) by the extrapolation of [`Settings::warm_start`] when the
    /// samples it uses were solved and converged.
    fn extrapolate_warm_start(&mut self) {
        let mode = self.solver.settings().warm_start;
        let h = mode.history();
        let done = self.traj.samples.len(); // samples 0 … k−1 recorded
        if h == 0 || done < h + 2 {
            return;
        }
        let converged = self.traj.samples[done - 1 - h..]
            .iter()
            .all(|s| s.report.is_some_and(|r| r.status == Status::Converged));
        if !converged {
            return;
        }
        let n = self.traj.n;
        let at = |back: usize| &self.traj.q[(done - 1 - back) * n..(done - back) * n];
        let (q1, q2) = (at(1), at(2));
        for j in 0..n {
            let q0 = self.q[j];
            self.q[j] = match mode {
                WarmStart::Previous => q0,
                WarmStart::Linear => 2.0 * q0 - q1[j],
                WarmStart::Quadratic => 3.0 * q0 - 3.0 * q1[j] + q2[j],
            };
        }
    }

    /// Solves the next sample; `None` when the path is done.
    pub fn step(&mut self) -> Option<Sample> {
        if self.k >= self.total {
            return None;
        }
        self.k += 1;
        let k = self.k;
        let t = k as f64 * self.dt;
        let target = Target { position: self.path.position(k, self.dt), rotation: self.rotation };
        self.q_prev.copy_from_slice(&self.q);
        self.extrapolate_warm_start();
        let sample = SampleInfo { k, t, q_prev: &self.q_prev };
        let start = Instant::now();
        let report = self.solver.solve(&mut self.problem, &target, &sample, &mut self.q);
        let micros = start.elapsed().as_secs_f64() * 1e6;
        let n = self.problem.dof();
        // The solver's last evaluation is usually at the returned q: reuse its frames.
        match self.solver.extended().frames_at(&self.q) {
            Some(f) => self.frames.copy_from_slice(f),
            None => forward(&self.problem.chain, &self.q, &mut self.frames),
        }
        let error = self.problem.task.error(&target, &self.frames[n]);
        let check = self.problem.objective.check(&TermContext {
            q: &self.q,
            frames: &self.frames,
            q_prev: &self.q_prev,
            t,
            chain: &self.problem.chain,
        });
        let observation = match self.monitor.as_mut() {
            Some(m) => m.observe(t, &self.q, &self.frames),
            None => Observation::default(),
        };
        let rec = Sample { k, t, report: Some(report), error, observation, violated: check.violated, micros };
        let task = self.problem.task;
        self.traj.q.extend_from_slice(&self.q);
        push_coords(&mut self.traj.xd, task, &target.position, &target.rotation);
        push_coords(&mut self.traj.x, task, &self.frames[n].p, &self.frames[n].r);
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
            out.extend_from_slice(p);
            // Rotation vector of r itself: log(r · Iᵀ).
            out.extend_from_slice(&orientation_error(r, &IDENTITY));
        }
    }
}

impl Sample {
    /// The solver status (`None` for the initial sample).
    pub fn status(&self) -> Option<Status> {
        self.report.map(|r| r.status)
    }
}
