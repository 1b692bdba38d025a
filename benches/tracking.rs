//! Criterion benchmarks: whole path samples as the tracker runs them (`Tracker::step`, warm-started
//! from the previous sample; path restarts are not timed), and the peer `k` on the same robots and
//! paths in the same run.
//!
//! Groups (ids `group/function`):
//! * `4r/<scenario>/<variant>`: the built-in 4R scenarios, Newton and inversion-free;
//! * `arm6d/<arm>/<obstacles>`: 6-D pose tracking on `arm7` and the Panda with 0, 1, 10 and 100
//!   superquadric obstacles (see `common::arm_tracker`); `<obstacles>_predict`: the same with the
//!   quadratic warm start ([`elude::inverse::solver::WarmStart::Quadratic`]); `<obstacles>_reuse`: with
//!   Newton's Jacobian reuse ([`elude::inverse::solver::JacobianPolicy::Reuse`]); `<obstacles>_fast`: both;
//!   the 4R `newton_predict`, `newton_reuse` and `newton_fast` are the scenario variants `predict`,
//!   `reuse` and `fast`;
//! * `arm6d/<arm>/10_internal[_predict|_fast]`: the 10 obstacles with the internal penalty, so that
//!   every constraint is active (gradient and Hessian at every evaluation);
//! * `planar_nr/<n>`: planar n-R chains, one circular obstacle (cost vs number of joints);
//! * `k/<robot>`: k's `JacobianIkSolver` (tolerance 1e-6, gain 1, warm-started) on the 4R circle C1,
//!   on `arm7` and on the Panda, same paths.
//!
//! The Panda benchmarks read `../shared/robots/panda.urdf` and are skipped, with a message, when it
//! is absent. With `ELUDE_BENCH_STATS=<part of an id>` (`=/` for all) each matching benchmark's set-up first runs its whole path once and
//! prints the solver statistics (iterations, statuses, closest constraint) to stderr.

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use elude::avoidance::obstacle::motion::{Pose, Static};
use elude::avoidance::obstacle::superquadric::Superquadric;
use elude::avoidance::penalty::Penalty;
use elude::control::path::Path;
use elude::control::tracker::Tracker;
use elude::inverse::extended::Problem;
use elude::inverse::objective::{MinDisplacement, Objective};
use elude::inverse::solver::{JacobianPolicy, Settings, WarmStart};
use elude::inverse::task::Task;
use k::prelude::*;

mod common;
use common::{Arm, Build, describe, scenario, time_steps};

/// Benchmarks one tracker, restarted through `build` when its path ends.
fn bench_tracker(c: &mut Criterion, group: &str, id: &str, build: Build) {
    let full = format!("{group}/{id}");
    if std::env::var("ELUDE_BENCH_STATS").is_ok_and(|f| full.contains(&f)) {
        describe(&full, build());
    }
    let mut t = build();
    let mut g = c.benchmark_group(group);
    g.bench_function(id, |b| b.iter_custom(|iters| time_steps(&mut t, &*build, iters)));
    g.finish();
}

fn samples_4r(c: &mut Criterion) {
    for (name, variants) in [
        ("s63_cyclic_free", &["newton", "predict", "reuse", "fast", "inversion_free"][..]),
        ("s61_euclid_limited", &["avoid", "predict", "reuse", "fast", "inversion_free"]),
        ("s622_superquadric_rect_limited", &["avoid", "inversion_free"]),
        ("s64_moving_linear", &["avoid", "inversion_free"]),
    ] {
        for &v in variants {
            let label = match v {
                "avoid" => "newton",
                "predict" => "newton_predict",
                "reuse" => "newton_reuse",
                "fast" => "newton_fast",
                v => v,
            };
            bench_tracker(c, "4r", &format!("{name}/{label}"), Box::new(move || scenario(name, v)));
        }
    }
}

fn samples_arm(c: &mut Criterion) {
    for arm in [Arm::Arm7, Arm::Panda] {
        let Some(chain) = arm.chain() else {
            common::panda_missing("arm6d/panda");
            continue;
        };
        for obstacles in [0usize, 1, 10, 100] {
            let (chain, q0) = (chain.clone(), arm.q0());
            let build: Build =
                Box::new(move || common::arm_tracker(&chain, &q0, obstacles, Settings::default()));
            bench_tracker(c, "arm6d", &format!("{}/{obstacles}", arm.name()), build);
        }
        // Newton with the quadratic warm start (J_e at every correction), with Jacobian reuse
        // (chord steps while they converge), and with both, 0 and 10 obstacles.
        let predict = Settings { warm_start: WarmStart::Quadratic, ..Settings::default() };
        let reuse = Settings { jacobian: JacobianPolicy::Reuse, ..Settings::default() };
        let fast = Settings { warm_start: WarmStart::Quadratic, ..reuse };
        for (label, settings) in [("predict", predict), ("reuse", reuse), ("fast", fast)] {
            for obstacles in [0usize, 10] {
                let (chain, q0) = (chain.clone(), arm.q0());
                let build: Build = Box::new(move || common::arm_tracker(&chain, &q0, obstacles, settings));
                bench_tracker(c, "arm6d", &format!("{}/{obstacles}_{label}", arm.name()), build);
            }
        }
        // Every constraint of the 10 obstacles active (internal penalty): gradients and Hessians of
        // all of them at every evaluation.
        for (label, settings) in [("", Settings::default()), ("_predict", predict), ("_fast", fast)] {
            let (chain, q0) = (chain.clone(), arm.q0());
            let build: Build = Box::new(move || {
                common::arm_tracker_with(
                    &chain,
                    &q0,
                    10,
                    settings,
                    elude::avoidance::penalty::Penalty::Internal,
                )
            });
            bench_tracker(c, "arm6d", &format!("{}/10_internal{label}", arm.name()), build);
        }
    }
}

/// q0 of the planar n-R chains: joint 1 at 0.3 rad, the others sharing 1.2 rad (the same arc for
/// every n).
fn planar_q0(n: usize) -> Vec<f64> {
    (0..n).map(|i| if i == 0 { 0.3 } else { 1.2 / (n - 1) as f64 }).collect()
}

/// A planar n-R tracker: circle C1's radius and speed (r = 1/π, 0.8 m/s, one lap, 2500 samples)
/// through the initial tip position (centre towards the base), minimum displacement, one circular obstacle (r = 0.2 m at
/// (0.9, −0.3)) with Euclidean constraints on every link (margin 0.1 m, limited internal penalty
/// h₀ = −0.2, weight 0.006).
pub fn planar_tracker(n: usize) -> Tracker {
    let chain = elude::model::robots::builtin(&format!("planar_{n}r")).unwrap();
    let q0 = planar_q0(n);
    let (p0, _) = common::tip(&chain, &q0);
    let radius = 1.0 / std::f64::consts::PI;
    // The circle goes through the initial tip with its centre towards the base, so it stays inside
    // the 2 m reach (a centre beside the tip put part of the lap beyond reach for n ≥ 16).
    let d = (p0[0] * p0[0] + p0[1] * p0[1]).sqrt();
    let (ux, uy) = (p0[0] / d, p0[1] / d);
    let path = Path::Circle {
        center: [p0[0] - radius * ux, p0[1] - radius * uy, 0.0],
        radius,
        speed: 0.8,
        laps: 1.0,
        start_angle: uy.atan2(ux),
        u: [1.0, 0.0, 0.0],
        v: [0.0, 1.0, 0.0],
    };
    let radii: Vec<f64> = (0..n).map(|k| chain.link_radius(k).unwrap_or(0.05)).collect();
    let obstacle = ObstacleConstraint::new(
        "circle",
        ConstraintKind::Euclidean((0..n).collect()),
        Superquadric::Circle { r: 0.2 },
        0.1,
        MarginMode::Paper,
        Penalty::LimitedInternal { h0: -0.2 },
        Arc::new(Static(Pose::planar(0.9, -0.3, 0.0))),
        &radii,
        None,
    )
    .unwrap();
    let objective = Objective::new()
        .with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap())
        .unwrap()
        .with(0.006, obstacle)
        .unwrap();
    let problem = Problem { chain, task: Task::Planar, objective };
    Tracker::new(problem, Settings::default(), path, 0.001, &q0, None).unwrap()
}

fn samples_planar_nr(c: &mut Criterion) {
    for n in [4usize, 8, 16, 32] {
        bench_tracker(c, "planar_nr", &n.to_string(), Box::new(move || planar_tracker(n)));
    }
}

/// The peer: k's Jacobian IK solver on one robot and path.
struct Peer {
    arm: k::SerialChain<f64>,
    solver: k::JacobianIkSolver<f64>,
    constraints: k::Constraints,
    q0: Vec<f64>,
    targets: Vec<k::Isometry3<f64>>,
    next: usize,
    failures: usize,
}

impl Peer {
    fn new(
        urdf: &std::path::Path,
        tip_joint: &str,
        q0: &[f64],
        planar: bool,
        targets: Vec<k::Isometry3<f64>>,
    ) -> Self {
        let chain = k::Chain::<f64>::from_urdf_file(urdf).unwrap();
        let arm = k::SerialChain::from_end(chain.find(tip_joint).unwrap());
        arm.set_joint_positions(q0).unwrap();
        let constraints = if planar {
            k::Constraints {
                rotation_x: false,
                rotation_y: false,
                rotation_z: false,
                position_z: false,
                ..Default::default()
            }
        } else {
            k::Constraints::default()
        };
        let solver = k::JacobianIkSolver::new(1e-6, 1e-6, 1.0, 50);
        Peer { arm, solver, constraints, q0: q0.to_vec(), targets, next: 0, failures: 0 }
    }

    fn restart(&mut self) {
        self.arm.set_joint_positions(&self.q0).unwrap();
        self.next = 0;
    }

    /// Solves the next sample; `false` when the path is done.
    fn step(&mut self) -> bool {
        let Some(target) = self.targets.get(self.next) else { return false };
        self.next += 1;
        if self.solver.solve_with_constraints(&self.arm, target, &self.constraints).is_err() {
            self.failures += 1;
        }
        true
    }

    fn time(&mut self, iters: u64) -> Duration {
        let mut total = Duration::ZERO;
        let mut done = 0;
        while done < iters {
            let start = Instant::now();
            while done < iters && self.step() {
                black_box(&self.arm);
                done += 1;
            }
            total += start.elapsed();
            if done < iters {
                self.restart();
            }
        }
        total
    }
}

/// The targets of a path, samples 1…K, as k isometries with a fixed rotation.
fn targets(path: &Path, dt: f64, rotation: &elude::scalar::Mat3<f64>) -> Vec<k::Isometry3<f64>> {
    let r = rotation;
    let m = k::nalgebra::Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    );
    let q = k::UnitQuaternion::from_rotation_matrix(&k::nalgebra::Rotation3::from_matrix_unchecked(m));
    (1..=path.samples(dt))
        .map(|i| {
            let p = path.position(i, dt);
            k::Isometry3::from_parts(k::Translation3::new(p[0], p[1], p[2]), q)
        })
        .collect()
}

/// Checks that k and elude agree on the tip pose at `q0` (same URDF, same tip frame).
fn check_same_tip(peer: &Peer, chain: &elude::Chain, q0: &[f64]) {
    let (p, r) = common::tip(chain, q0);
    let t = peer.arm.end_transform();
    let kr = t.rotation.to_rotation_matrix();
    let mut err = 0.0f64;
    for i in 0..3 {
        err = err.max((t.translation.vector[i] - p[i]).abs());
        for j in 0..3 {
            err = err.max((kr[(i, j)] - r[i][j]).abs());
        }
    }
    assert!(err < 1e-9, "k and elude disagree on the tip pose at q0 by {err}");
}

fn bench_peer(c: &mut Criterion, id: &str, mut peer: Peer) {
    let n = peer.targets.len();
    while peer.step() {}
    eprintln!("k/{id}: {n} samples, {} not converged (k keeps the previous solution then)", peer.failures);
    peer.restart();
    let mut g = c.benchmark_group("k");
    g.bench_function(id, |b| b.iter_custom(|iters| peer.time(iters)));
    g.finish();
}

fn peer_k(c: &mut Criterion) {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // The 4R on circle C1 (the path of s63_cyclic_free, one lap).
    let t4 = scenario("s63_cyclic_free", "newton");
    let q0 = t4.q().to_vec();
    let Path::Circle { center, radius, speed, start_angle, u, v, .. } = common::c1() else { unreachable!() };
    let path = Path::Circle { center, radius, speed, laps: 1.0, start_angle, u, v };
    let peer = Peer::new(
        &root.join("robots/planar_4r.urdf"),
        "tip_joint",
        &q0,
        true,
        targets(&path, 0.001, &elude::scalar::IDENTITY),
    );
    check_same_tip(&peer, &t4.problem().chain, &q0);
    bench_peer(c, "4r_circle", peer);
    // The 7-joint arms on the pose path of `arm6d`.
    for arm in [Arm::Arm7, Arm::Panda] {
        let (urdf, tip_joint) = match arm {
            Arm::Arm7 => (root.join("robots/arm7.urdf"), "tool_joint"),
            Arm::Panda => match common::panda_urdf() {
                Some(p) => (p, "panda_hand_tcp_joint"),
                None => {
                    common::panda_missing("k/panda");
                    continue;
                }
            },
        };
        let chain = arm.chain().unwrap();
        let q0 = arm.q0();
        let (p0, r0) = common::tip(&chain, &q0);
        let peer =
            Peer::new(&urdf, tip_joint, &q0, false, targets(&common::arm_path(&p0), common::ARM_DT, &r0));
        check_same_tip(&peer, &chain, &q0);
        bench_peer(c, &format!("{}_6d", arm.name()), peer);
    }
}

fn config() -> Criterion {
    Criterion::default().configure_from_args()
}

criterion_group! {
    name = benches;
    config = config();
    targets = samples_4r, samples_arm, samples_planar_nr, peer_k
}
criterion_main!(benches);
