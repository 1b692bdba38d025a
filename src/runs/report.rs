//! Run summaries (`summary.json`) and per-sample records (`trajectory.csv`).
//!
//! The library writes to any `std::io::Write` the caller gives; it opens no files itself.
//! Units: metres, radians, seconds, microseconds for timings.

use std::io::Write;

use serde::Serialize;

use crate::control::tracker::Trajectory;
use crate::inverse::solver::Status;
use crate::runs::scenario::StartSource;

/// What a run achieved, as written to `summary.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Variant name (`base` when none).
    pub variant: String,
    /// Solved samples `K`.
    pub samples: usize,
    /// Largest number of corrections at one sample.
    pub iterations_max: usize,
    /// Mean corrections per sample.
    pub iterations_mean: f64,
    /// Samples that stopped at N_max.
    pub nmax_hits: usize,
    /// Samples that did not converge (any status but `converged`).
    pub not_converged: usize,
    /// Samples per status, e.g. `{"converged": 3000}`.
    pub statuses: std::collections::BTreeMap<String, usize>,
    /// Largest end-effector position error over the solved samples \[m\].
    pub ee_error_max: f64,
    /// Largest end-effector orientation error \[rad\] (pose tasks; 0 otherwise).
    pub ee_orientation_error_max: f64,
    /// Largest position error over the converged samples \[m\].
    pub ee_error_max_converged: f64,
    /// Whether every sample converged.
    pub converged_all: bool,
    /// Median wall time of a sample's solve \[µs\].
    pub time_per_sample_median_us: f64,
    /// Cyclic paths: `max_j |q_j(k) − q_j(k − samples_per_lap)|` over the last lap \[rad\]; null otherwise.
    pub repeatability_rad: Option<f64>,
    /// Smallest exact clearance over all samples \[m\] (negative: collision); null without obstacles.
    pub clearance_min: Option<f64>,
    /// Exact clearance at the start, k = 0 \[m\].
    pub clearance_initial: Option<f64>,
    /// Largest shortfall of the exact clearance below what the constraints promised \[m\].
    pub promise_gap_max: Option<f64>,
    /// Smallest exact self-clearance over all samples \[m\] (negative: the arm hits itself); null
    /// when self-collision is not monitored.
    pub self_clearance_min: Option<f64>,
    /// The two links closest at the smallest self-clearance (`link_a – link_b`).
    pub self_clearance_pair: Option<String>,
    /// Samples at which some constraint was violated (`h ≥ 0` for barriers).
    pub violated_samples: usize,
    /// Newton iterations that fell back to the inversion-free step.
    pub fallbacks: usize,
    /// Position error of the tip at the start, k = 0, against the path's first point \[m\].
    pub ee_error_initial: f64,
    /// `max_k max_i |q̇_k,i| / v_max,i` over the joints with a velocity limit (`q̇_k = (q_k −
    /// q_{k−1}) / dt`): ≤ 1 when the limits were kept.
    pub qdot_ratio_max: f64,
    /// `max_k max_i |q̈_k,i| / a_max,i` over the joints with an acceleration limit, by backward
    /// differences from rest (`q̈_k = (q̇_k − q̇_{k−1}) / dt`); 0 when no joint has one.
    pub qddot_ratio_max: f64,
    /// `max_k max_i |q⃛_k,i| / j_max,i` over the joints with a jerk limit, by backward differences from
    /// rest; 0 when no joint has one.
    pub qdddot_ratio_max: f64,
    /// How many joints have each kind of limit (a verdict names only the kinds given).
    pub limits_given: LimitKinds,
    /// Samples with some joint outside its position range (0 when the limits are enforced).
    pub position_limit_violations: usize,
    /// Whether the controller enforced the limits.
    pub limits_enforced: bool,
    /// How many samples each limit acted on (held a joint, or scaled the task).
    pub limited_samples: LimitedCounts,
    /// Largest tip position error over the samples where a limit acted \[m\] (0 when none did).
    pub task_lag_max: f64,
    /// Chatter: how often a joint reversed from one sample to the next while moving faster than 90 %
    /// of its velocity limit both times (0 on a smooth run).
    pub velocity_reversals: usize,
    /// 99th percentile of the wall time per sample \[µs\].
    pub time_per_sample_p99_us: f64,
    /// Largest wall time of a sample \[µs\].
    pub time_per_sample_max_us: f64,
    /// The start configuration, sample 0 [rad or m].
    pub q0: Vec<f64>,
    /// Where the start came from: the scenario's `q0` (`given`) or the IK of the path's first pose
    /// (`ik`).
    pub q0_source: StartSource,
}

/// How many of a run's joints have each kind of limit.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Default)]
pub struct LimitKinds {
    /// Joints.
    pub joints: usize,
    /// Joints with a finite position range.
    pub position: usize,
    /// Joints with a velocity limit.
    pub velocity: usize,
    /// Joints with an acceleration limit.
    pub acceleration: usize,
    /// Joints with a jerk limit.
    pub jerk: usize,
}

impl LimitKinds {
    /// The counts of `bounds`.
    pub fn of(b: &crate::control::Bounds) -> Self {
        let count = |v: &[f64]| v.iter().filter(|x| x.is_finite()).count();
        LimitKinds {
            joints: b.dof(),
            position: (0..b.dof()).filter(|&i| b.lower[i].is_finite() || b.upper[i].is_finite()).count(),
            velocity: count(&b.velocity),
            acceleration: count(&b.acceleration),
            jerk: count(&b.jerk),
        }
    }
}

/// Samples on which limits acted, per kind.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Default)]
pub struct LimitedCounts {
    /// Any limit.
    pub any: usize,
    /// A position range held a joint.
    pub position: usize,
    /// A velocity bound held a joint.
    pub velocity: usize,
    /// An acceleration bound held a joint (or some joint's box was infeasible).
    pub acceleration: usize,
    /// A jerk bound held a joint.
    pub jerk: usize,
    /// The obstacle guard pulled a command back.
    pub obstacle: usize,
    /// The task step was scaled (the tip lagged).
    pub scaled: usize,
}

impl Summary {
    /// Summarises a trajectory whose start came from `q0_source`.
    pub fn new(scenario: &str, variant: &str, traj: &Trajectory, q0_source: StartSource) -> Self {
        let solved = &traj.samples[1.min(traj.samples.len())..];
        let reports: Vec<_> = solved.iter().filter_map(|s| s.report).collect();
        let iterations_max = reports.iter().map(|r| r.iterations).max().unwrap_or(0);
        let iterations_mean = if reports.is_empty() {
            0.0
        } else {
            reports.iter().map(|r| r.iterations as f64).sum::<f64>() / reports.len() as f64
        };
        let mut statuses = std::collections::BTreeMap::new();
        for r in &reports {
            *statuses.entry(r.status.name().to_string()).or_insert(0) += 1;
        }
        let converged = |s: &&crate::control::tracker::Sample| s.status() == Some(Status::Converged);
        let mut times: Vec<f64> = solved.iter().map(|s| s.micros).collect();
        times.sort_by(f64::total_cmp);
        let median = if times.is_empty() { 0.0 } else { times[times.len() / 2] };
        let p99 =
            if times.is_empty() { 0.0 } else { times[((times.len() - 1) as f64 * 0.99).round() as usize] };
        let n = traj.n;
        let b = &traj.bounds;
        let (mut qdot_ratio_max, mut qddot_ratio_max, mut qdddot_ratio_max) = (0.0f64, 0.0f64, 0.0f64);
        let mut position_limit_violations = 0;
        for k in 0..traj.samples.len() {
            let q = traj.q(k);
            if q.iter().enumerate().any(|(i, v)| *v < b.lower[i] || *v > b.upper[i]) {
                position_limit_violations += 1;
            }
            for i in 0..n {
                if b.velocity[i].is_finite() {
                    qdot_ratio_max = qdot_ratio_max.max(traj.qd(k, i).abs() / b.velocity[i]);
                }
                if b.acceleration[i].is_finite() {
                    qddot_ratio_max = qddot_ratio_max.max(traj.qdd(k, i).abs() / b.acceleration[i]);
                }
                if b.jerk[i].is_finite() {
                    qdddot_ratio_max = qdddot_ratio_max.max(traj.qddd(k, i).abs() / b.jerk[i]);
                }
            }
        }
        let mut velocity_reversals = 0;
        for k in 2..traj.samples.len() {
            for i in 0..n {
                let (a, b) = (traj.qd(k - 1, i), traj.qd(k, i));
                let fast = 0.9 * traj.bounds.velocity[i];
                if a.abs() > fast && b.abs() > fast && a * b < 0.0 {
                    velocity_reversals += 1;
                }
            }
        }
        let mut limited_samples = LimitedCounts::default();
        let mut task_lag_max = 0.0f64;
        for s in solved {
            let l = s.limited;
            limited_samples.any += l.any() as usize;
            limited_samples.position += l.position as usize;
            limited_samples.velocity += l.velocity as usize;
            limited_samples.acceleration += l.acceleration as usize;
            limited_samples.jerk += l.jerk as usize;
            limited_samples.obstacle += l.obstacle as usize;
            limited_samples.scaled += l.scaled as usize;
            if l.any() {
                task_lag_max = task_lag_max.max(s.error.position);
            }
        }
        let repeatability_rad = traj.lap.and_then(|lap| {
            let k_end = traj.solved();
            (lap > 0 && k_end >= 2 * lap).then(|| {
                let mut worst = 0.0f64;
                for k in k_end - lap + 1..=k_end {
                    for (a, b) in traj.q(k).iter().zip(traj.q(k - lap)) {
                        worst = worst.max((a - b).abs());
                    }
                }
                worst
            })
        });
        let fold_min = |it: &mut dyn Iterator<Item = f64>| {
            it.fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
        };
        Summary {
            scenario: scenario.into(),
            variant: variant.into(),
            samples: solved.len(),
            iterations_max,
            iterations_mean,
            nmax_hits: reports.iter().filter(|r| r.status == Status::IterationLimit).count(),
            not_converged: reports.iter().filter(|r| r.status != Status::Converged).count(),
            statuses,
            ee_error_max: solved.iter().map(|s| s.error.position).fold(0.0, f64::max),
            ee_orientation_error_max: solved.iter().map(|s| s.error.orientation).fold(0.0, f64::max),
            ee_error_max_converged: solved
                .iter()
                .filter(converged)
                .map(|s| s.error.position)
                .fold(0.0, f64::max),
            converged_all: reports.iter().all(|r| r.status == Status::Converged),
            time_per_sample_median_us: median,
            repeatability_rad,
            clearance_min: fold_min(&mut traj.samples.iter().filter_map(|s| s.observation.clearance)),
            clearance_initial: traj.samples.first().and_then(|s| s.observation.clearance),
            promise_gap_max: fold_min(
                &mut traj.samples.iter().filter_map(|s| s.observation.promise_gap.map(|g| -g)),
            )
            .map(|g| -g),
            self_clearance_min: fold_min(
                &mut traj.samples.iter().filter_map(|s| s.observation.self_clearance),
            ),
            self_clearance_pair: None,
            violated_samples: solved.iter().filter(|s| s.violated > 0).count(),
            fallbacks: reports.iter().map(|r| r.fallbacks).sum(),
            ee_error_initial: traj.samples.first().map_or(0.0, |s| s.error.position),
            qdot_ratio_max,
            qddot_ratio_max,
            qdddot_ratio_max,
            limits_given: LimitKinds::of(b),
            position_limit_violations,
            limits_enforced: b.enforce,
            limited_samples,
            task_lag_max,
            velocity_reversals,
            time_per_sample_p99_us: p99,
            time_per_sample_max_us: times.last().copied().unwrap_or(0.0),
            q0: if traj.samples.is_empty() { vec![] } else { traj.q(0).to_vec() },
            q0_source,
        }
    }

    /// The summary as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// Writes `trajectory.csv`: header
/// `k,t,q1..qn,qd1..qdn,qdd1..qddn,xd…,x…,iterations,initial_residual,residual,status,limited,faults,clearance,self_clearance`.
/// `qd` are the joint velocities `(q_k − q_{k−1})/dt` and `qdd` the accelerations `(q̇_k − q̇_{k−1})/dt`
/// (backward differences from rest); the coordinate columns are `xd_x,xd_y[,xd_z]`
/// and `x_x,…` for positions \[m\], followed for pose tasks by the orientation as a rotation vector
/// `θ·u` (axis `u` times angle `θ`, in the base frame) `xd_rotvec_x,xd_rotvec_y,xd_rotvec_z`
/// (`x_rotvec_…`) \[rad\], made continuous along the run (see
/// [`crate::inverse::task::continuous_rotation_vector`]);
/// `initial_residual`: `‖ε‖₂` at the warm start; `limited`: the limits that acted, joined by `+`
/// (`position`, `velocity`, `acceleration`, `jerk`, `scaled`, `obstacle`; empty when none); `faults`: input faults
/// (`target_refused`, `obstacle_stale`, `collision`, `self_collision`); `clearance` and
/// `self_clearance` \[m\] the exact clearances to the obstacles and between the arm's own bodies. Sample 0 has status `start`, iterations 0 and
/// empty residuals; missing clearances are empty.
pub fn write_csv(traj: &Trajectory, out: &mut impl Write) -> std::io::Result<()> {
    let (n, m) = (traj.n, traj.m);
    let mut header = vec!["k".to_string(), "t".to_string()];
    header.extend((1..=n).map(|i| format!("q{i}")));
    header.extend((1..=n).map(|i| format!("qd{i}")));
    header.extend((1..=n).map(|i| format!("qdd{i}")));
    let names = ["x", "y", "z", "rotvec_x", "rotvec_y", "rotvec_z"];
    let coords: &[&str] = if m == 2 { &names[..2] } else { &names[..m] };
    header.extend(coords.iter().map(|c| format!("xd_{c}")));
    header.extend(coords.iter().map(|c| format!("x_{c}")));
    header.extend(
        [
            "iterations",
            "initial_residual",
            "residual",
            "status",
            "limited",
            "faults",
            "clearance",
            "self_clearance",
        ]
        .map(String::from),
    );
    writeln!(out, "{}", header.join(","))?;
    for (k, s) in traj.samples.iter().enumerate() {
        write!(out, "{},{}", s.k, s.t)?;
        for v in traj.q(k) {
            write!(out, ",{v}")?;
        }
        for i in 0..n {
            write!(out, ",{}", traj.qd(k, i))?;
        }
        for i in 0..n {
            write!(out, ",{}", traj.qdd(k, i))?;
        }
        for v in &traj.xd[k * m..(k + 1) * m] {
            write!(out, ",{v}")?;
        }
        for v in &traj.x[k * m..(k + 1) * m] {
            write!(out, ",{v}")?;
        }
        match s.report {
            Some(r) => {
                write!(out, ",{},{},{},{}", r.iterations, r.initial_residual, r.residual, r.status.name())?
            }
            None => write!(out, ",0,,,start")?,
        }
        write!(out, ",{},{}", s.limited.label(), s.faults.label())?;
        match s.observation.clearance {
            Some(c) => write!(out, ",{c}")?,
            None => write!(out, ",")?,
        }
        match s.observation.self_clearance {
            Some(c) => writeln!(out, ",{c}")?,
            None => writeln!(out, ",")?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row has the header's columns, and the solver columns hold the sample's report.
    #[test]
    fn trajectory_csv_rows_match_the_header_and_the_reports() {
        let scenario =
            crate::runs::suite::builtin("s61_euclid_limited").unwrap().resolve(Some("fast")).unwrap();
        let traj = crate::runs::suite::run(&scenario).unwrap().trajectory;
        let mut out = Vec::new();
        write_csv(&traj, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (it, r0, r, st) = (col("iterations"), col("initial_residual"), col("residual"), col("status"));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), traj.samples.len());
        for (row, s) in rows.iter().zip(&traj.samples) {
            assert_eq!(row.len(), header.len(), "sample {}", s.k);
            match s.report {
                None => assert_eq!((row[it], row[r0], row[r], row[st]), ("0", "", "", "start")),
                Some(rep) => {
                    assert_eq!(row[it].parse::<usize>().unwrap(), rep.iterations);
                    assert_eq!(row[r0].parse::<f64>().unwrap(), rep.initial_residual);
                    assert_eq!(row[r].parse::<f64>().unwrap(), rep.residual);
                    assert_eq!(row[st], rep.status.name());
                }
            }
        }
    }

    /// A pose task's CSV names its orientation columns as rotation-vector components, and their values
    /// are the rotation vector of the reached orientation (norm = the rotation angle, at most π
    /// before the continuity unwrapping lets it grow).
    #[test]
    fn pose_csv_labels_the_orientation_columns() {
        let scenario =
            crate::runs::suite::builtin("arm7_pose_sphere").unwrap().resolve(Some("avoid")).unwrap();
        let traj = crate::runs::suite::run(&scenario).unwrap().trajectory;
        let mut out = Vec::new();
        write_csv(&traj, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        for prefix in ["xd", "x"] {
            for c in ["x", "y", "z", "rotvec_x", "rotvec_y", "rotvec_z"] {
                assert!(header.contains(&format!("{prefix}_{c}").as_str()), "{prefix}_{c} in {header:?}");
            }
        }
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let row: Vec<f64> = text
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .take(col("x_rotvec_z") + 1)
            .map(|v| v.parse().unwrap())
            .collect();
        let angle = (0..3).map(|i| row[col("x_rotvec_x") + i].powi(2)).sum::<f64>().sqrt();
        // arm7_pose_sphere's tool points down: rpy = [π, 0, π] is a rotation by π.
        assert!((angle - std::f64::consts::PI).abs() < 1e-6, "{angle}");
    }
}
