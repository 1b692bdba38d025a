//! Shared set-up of the benchmarks: trackers for the built-in scenarios, the 7-joint pose problems
//! built in code, and a timing loop that measures `Tracker::step` only.
//!
//! Timing: [`time_steps`] runs consecutive samples of one long-lived tracker under a running clock;
//! when the path ends the clock is stopped, the tracker is rebuilt (not timed) and the clock restarts.
//! So every measured iteration is one whole path sample as the tracker runs it, warm-started from the
//! previous one, and the samples cycle through the whole path.

#![allow(dead_code)]

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use elude::avoidance::obstacle::motion::{Pose, Static};
use elude::avoidance::obstacle::superquadric::Superquadric;
use elude::avoidance::penalty::Penalty;
use elude::control::path::Path;
use elude::control::tracker::Tracker;
use elude::inverse::extended::Problem;
use elude::inverse::objective::{MinDisplacement, Objective};
use elude::inverse::solver::Settings;
use elude::inverse::task::Task;
use elude::kinematics::forward::tip_pose;
use elude::model::chain::Chain;
use elude::runs::suite;
use elude::scalar::{IDENTITY, Mat3, Vec3};

/// Everything needed to (re)build a tracker.
pub type Build = Box<dyn Fn() -> Tracker>;

/// A tracker for a built-in scenario variant.
pub fn scenario(name: &str, variant: &str) -> Tracker {
    let file = suite::builtin(name).unwrap();
    let built = file.resolve(Some(variant)).unwrap().build().unwrap();
    built.tracker().unwrap()
}

/// Times `iters` consecutive samples of `tracker`, rebuilding it (untimed) when its path ends.
pub fn time_steps(tracker: &mut Tracker, build: &dyn Fn() -> Tracker, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let start = Instant::now();
        while done < iters {
            match tracker.step() {
                Some(s) => {
                    black_box(s);
                    done += 1;
                }
                None => break,
            }
        }
        total += start.elapsed();
        if done < iters {
            *tracker = build();
        }
    }
    total
}

/// The Panda URDF of the shared fixtures, if present.
pub fn panda_urdf() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/robots/panda.urdf");
    if p.is_file() { Some(p) } else { None }
}

/// Prints the skip message for benchmarks that need the Panda.
pub fn panda_missing(what: &str) {
    eprintln!(
        "skipping {what}: ../shared/robots/panda.urdf not found (the Panda benchmarks need the shared fixtures)"
    );
}

/// The Panda chain, `panda_link0` → `panda_hand_tcp`.
pub fn panda_chain(urdf: &std::path::Path) -> Chain {
    elude::model::urdf::load_file(urdf, Some("panda_link0"), Some("panda_hand_tcp"), &[]).unwrap()
}

/// Which 7-joint arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arm {
    /// The repository's `arm7` (iiwa 14 kinematics).
    Arm7,
    /// The Franka Panda of `../shared/robots/panda.urdf`.
    Panda,
}

impl Arm {
    /// Name used in benchmark ids.
    pub fn name(self) -> &'static str {
        match self {
            Arm::Arm7 => "arm7",
            Arm::Panda => "panda",
        }
    }

    /// The chain (`None`: the Panda file is absent).
    pub fn chain(self) -> Option<Chain> {
        match self {
            Arm::Arm7 => Some(elude::model::robots::arm7()),
            Arm::Panda => panda_urdf().map(|p| panda_chain(&p)),
        }
    }

    /// The initial configuration (elbow bent, away from singularities and joint limits).
    pub fn q0(self) -> Vec<f64> {
        match self {
            // The Panda's "ready" posture.
            Arm::Panda => {
                use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
                vec![0.0, -FRAC_PI_4, 0.0, -3.0 * FRAC_PI_4, 0.0, FRAC_PI_2, FRAC_PI_4]
            }
            Arm::Arm7 => vec![0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0],
        }
    }
}

/// The 6-D pose path of the 7-joint benchmarks: one lap of a circle of radius 0.1 m at 0.2 m/s in the
/// base y-z plane through the initial tip position (start angle 0, so the path starts there), the
/// orientation held at the initial one; dt = 1 ms (3142 samples).
pub const ARM_RADIUS: f64 = 0.1;
/// Tip speed on the arm path [m/s].
pub const ARM_SPEED: f64 = 0.2;
/// Sample period of the arm path [s].
pub const ARM_DT: f64 = 0.001;

/// The pose path for an arm starting at tip position `p0`.
pub fn arm_path(p0: &Vec3<f64>) -> Path {
    Path::Circle {
        center: [p0[0], p0[1] - ARM_RADIUS, p0[2]],
        radius: ARM_RADIUS,
        speed: ARM_SPEED,
        laps: 1.0,
        start_angle: 0.0,
        u: [0.0, 1.0, 0.0],
        v: [0.0, 0.0, 1.0],
    }
}

/// The tip pose at `q0`: position and rotation.
pub fn tip(chain: &Chain, q0: &[f64]) -> (Vec3<f64>, Mat3<f64>) {
    let f = tip_pose(chain, q0).unwrap();
    (f.p, f.r)
}

/// The obstacle constraints of the arm benchmarks: `count` box-like superquadrics
/// (`S = (x/a)⁴ + (y/b)⁴ + (z/c)⁴ − 1`, half extents 0.06 m), each constraining 10 points of the arm
/// (mid-points and ends of links 2…6), margin 0.05 m, weight 1e-4, with `penalty` (the benchmarks:
/// limited internal `h₀ = −400`, or internal).
///
/// Obstacle 0 sits 0.22 m beyond the start of the tip path (radially, away from the base): its
/// penalty acts during the lap. The others lie on rings of radius 0.75–1.2 m around the base at
/// heights 0.1–0.9 m, at azimuths 60°…300° away from the arm: with the limited internal penalty
/// they are out of its range (one `f64` evaluation per constraint, they do not push); with the
/// internal penalty (`−1/h`, acting everywhere) every constraint's gradient and Hessian are
/// computed at every evaluation.
pub fn arm_obstacles(chain: &Chain, q0: &[f64], count: usize, penalty: Penalty) -> Vec<ObstacleConstraint> {
    let (p0, _) = tip(chain, q0);
    let n = chain.dof();
    let radii: Vec<f64> = (0..n).map(|k| chain.link_radius(k).unwrap_or(0.05)).collect();
    let points: Vec<(usize, f64)> = (2..n).flat_map(|k| [(k, 0.5), (k, 1.0)]).collect();
    let shape = Superquadric::Even { a: 0.06, b: 0.06, c: 0.06, n: 2 };
    let horiz = (p0[0] * p0[0] + p0[1] * p0[1]).sqrt().max(1e-9);
    (0..count)
        .map(|i| {
            let centre = if i == 0 {
                let d = 0.22;
                [p0[0] + d * p0[0] / horiz, p0[1] + d * p0[1] / horiz, p0[2]]
            } else {
                let j = (i - 1) as f64;
                let az = (60.0 + (j * 37.0) % 240.0).to_radians();
                let r = 0.75 + 0.05 * (j % 10.0);
                let z = 0.1 + 0.08 * ((j * 3.0) % 11.0);
                [r * az.cos(), r * az.sin(), z]
            };
            ObstacleConstraint::new(
                format!("box{i}"),
                ConstraintKind::Points(points.clone()),
                shape,
                0.05,
                MarginMode::Paper,
                penalty,
                Arc::new(Static(Pose { rotation: IDENTITY, translation: centre })),
                &radii,
                None,
            )
            .unwrap()
        })
        .collect()
}

/// The penalty of most arm benchmarks: limited internal, `h₀ = −400`.
pub const ARM_PENALTY: Penalty = Penalty::LimitedInternal { h0: -400.0 };

/// A 6-D pose tracker on `chain` from `q0` with the minimum-displacement objective and `obstacles`
/// obstacles (see [`arm_obstacles`]) with [`ARM_PENALTY`]; Newton, η = 1, ε_lim = 1e-6, N_max = 50,
/// unless `settings` say otherwise.
pub fn arm_tracker(chain: &Chain, q0: &[f64], obstacles: usize, settings: Settings) -> Tracker {
    arm_tracker_with(chain, q0, obstacles, settings, ARM_PENALTY)
}

/// [`arm_tracker`] with another penalty for the obstacles.
pub fn arm_tracker_with(
    chain: &Chain,
    q0: &[f64],
    obstacles: usize,
    settings: Settings,
    penalty: Penalty,
) -> Tracker {
    let n = chain.dof();
    let mut objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap()).unwrap();
    for o in arm_obstacles(chain, q0, obstacles, penalty) {
        objective.push(1e-4, Box::new(o)).unwrap();
    }
    let (p0, r0) = tip(chain, q0);
    let problem = Problem { chain: chain.clone(), task: Task::Pose, objective };
    Tracker::new(problem, settings, arm_path(&p0), ARM_DT, q0, Some(r0)).unwrap()
}

/// Runs a whole path once and prints the solver statistics (iterations, statuses, violated
/// constraints), to show what the timed samples do.
pub fn describe(id: &str, mut t: Tracker) {
    let (mut samples, mut iters, mut max_iters, mut bad, mut violated) =
        (0usize, 0usize, 0usize, 0usize, 0usize);
    let mut h_max = f64::NEG_INFINITY;
    while let Some(s) = t.step() {
        samples += 1;
        let p = t.problem();
        let frames = elude::kinematics::forward::frames(&p.chain, t.q()).unwrap();
        let check = p.objective.check(&elude::inverse::objective::TermContext {
            q: t.q(),
            frames: &frames,
            q_prev: t.q(),
            t: s.t,
            chain: &p.chain,
        });
        if let Some(h) = check.h_max {
            h_max = h_max.max(h);
        }
        let r = s.report.unwrap();
        iters += r.iterations;
        max_iters = max_iters.max(r.iterations);
        if r.status != elude::inverse::solver::Status::Converged {
            bad += 1;
        }
        violated += usize::from(s.violated > 0);
    }
    eprintln!(
        "{id}: {samples} samples, {:.2} iterations/sample (max {max_iters}), {bad} not converged, {violated} with a violated constraint, largest constraint value h = {h_max:.4}",
        iters as f64 / samples as f64
    );
}

/// Circle C1 of the 4R scenarios (centre (0.7, 0.45), r = 1/π, 0.8 m/s, start angle π/2), as the
/// built-in `s63_cyclic_free` states it.
pub fn c1() -> Path {
    suite::builtin("s63_cyclic_free").unwrap().resolve(Some("newton")).unwrap().build().unwrap().path
}
