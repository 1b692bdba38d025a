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

/// Solutions kept for the extrapolated warm starts (the quadratic one needs three).
const ROOTS: usize = 3;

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
    /// Newton root estimates of the last [`ROOTS`] converged solutions, sample `j` in slot `j % ROOTS`
    /// (used by the extrapolated warm starts).
    roots: Vec<f64>,
    /// The offsets `e_j = q_j − r_j` of those solutions from their root estimates, same slots.
    offsets: Vec<f64>,
    /// Scratch for the extrapolation (length n).
    work: Vec<f64>,
    /// How many of the latest samples in a row converged and have an entry in `roots` (≤ [`ROOTS`]).
    rooted: usize,
    frames: Vec<Frame<f64>>,
    k: usize,
    total: usize,
    monitor: Option<Box<dyn Monitor>>,
    traj: Trajectory,
}

impl Tracker {
    /// Prepares a run from `q0` at period `dt` [s]. For pose tasks the orientation target is the path's
    /// ([`Path::rotation`]) when it prescribes one, otherwise `rotation`, or the initial tip orientation
    /// when `None`.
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
        let target =
            Target { position: path.position(0, dt), rotation: path.rotation(0, dt).unwrap_or(rotation) };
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
            roots: vec![0.0; ROOTS * n],
            offsets: vec![0.0; ROOTS * n],
            work: vec![0.0; n],
            rooted: 0,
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
    ///
    /// A solution `q_j` is accepted anywhere within ε_lim of its root, so the solutions themselves
    /// carry an error of the order of the tolerance, which `3q₁ − 3q₂ + q₃` amplifies by up to √19.
    /// The extrapolation therefore works on the Newton root estimates `r_j` of the solutions
    /// ([`Solver::root_estimate`]), with offsets `e_j = q_j − r_j`. The roots are not independent of
    /// the solutions, though: each sample's objective is anchored at the previous solution (`q_prev`
    /// of minimum displacement), so along ker J the root of sample `k` moves with `q_{k−1}`:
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
    /// roots alone along ker J would double them from sample to sample).
    fn extrapolate_warm_start(&mut self) {
        let mode = self.solver.settings().warm_start;
        let h = mode.history();
        if h == 0 || self.rooted < h + 1 {
            return;
        }
        let n = self.traj.n;
        let k = self.k; // the sample about to be solved
        let slot = |back: usize| (k - back) % ROOTS * n;
        let (s1, s2, s3) = (slot(1), slot(2), slot(3.min(k)));
        let (r, e) = (&self.roots, &self.offsets);
        for j in 0..n {
            let (p, d) = match mode {
                WarmStart::Previous => (self.q[j], 0.0),
                WarmStart::Linear => (2.0 * r[s1 + j] - r[s2 + j], e[s1 + j] - e[s2 + j]),
                WarmStart::Quadratic => {
                    (3.0 * r[s1 + j] - 3.0 * r[s2 + j] + r[s3 + j], e[s1 + j] - 2.0 * e[s2 + j] + e[s3 + j])
                }
            };
            self.q[j] = p;
            self.work[j] = d;
        }
        if self.solver.project_onto_kernel(&mut self.work) {
            for (q, d) in self.q.iter_mut().zip(&self.work) {
                *q += d;
            }
        }
    }

    /// Records the root estimate and offset of sample `k`'s solution for the extrapolated warm
    /// starts.
    fn record_root(&mut self, k: usize, status: Status) {
        if self.solver.settings().warm_start.history() == 0 {
            return;
        }
        if status != Status::Converged {
            self.rooted = 0;
            return;
        }
        let n = self.traj.n;
        let at = k % ROOTS * n..(k % ROOTS + 1) * n;
        self.solver.root_estimate(&self.q, &mut self.roots[at.clone()]);
        for ((e, q), r) in self.offsets[at.clone()].iter_mut().zip(&self.q).zip(&self.roots[at]) {
            *e = q - r;
        }
        self.rooted = (self.rooted + 1).min(ROOTS);
    }

    /// Solves the next sample; `None` when the path is done.
    pub fn step(&mut self) -> Option<Sample> {
        if self.k >= self.total {
            return None;
        }
        self.k += 1;
        let k = self.k;
        let t = k as f64 * self.dt;
        let target = Target {
            position: self.path.position(k, self.dt),
            rotation: self.path.rotation(k, self.dt).unwrap_or(self.rotation),
        };
        self.q_prev.copy_from_slice(&self.q);
        self.extrapolate_warm_start();
        let sample = SampleInfo { k, t, q_prev: &self.q_prev };
        let start = Instant::now();
        let report = self.solver.solve(&mut self.problem, &target, &sample, &mut self.q);
        self.record_root(k, report.status);
        let micros = start.elapsed().as_secs_f64() * 1e6;
        let n = self.problem.dof();
        // The solver's last evaluation is usually at the returned q: reuse its frames.
        match self.solver.extended().frames_at(&self.problem.chain, &self.q) {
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
