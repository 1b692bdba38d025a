//! Criterion benchmarks of the per-tick controller with hard limits enforced
//! ([`elude::control::Controller::step`]), and its tail latencies.
//!
//! `controller/<arm>/10`: 6-D pose on `arm7` and the Panda along the circle of the arm benchmarks
//! (`common::arm_path`, driven lap after lap: the circle is closed, so the loop never restarts),
//! the 10 superquadric obstacles of `common::arm_obstacles` registered as sensed obstacles (their
//! poses set through `set_obstacle_pose` every tick, as a loop with a tracker would), limits enforced
//! (URDF position and velocity limits), fast settings (Jacobian reuse and the quadratic warm start).
//!
//! After criterion's measurement, each arm runs 100 000 further ticks timed one by one and prints
//! p50, p99, p99.9 and max [µs] (criterion reports the median of batches, not the tail of single
//! ticks), with the statuses and limits seen; then the same 100 000 ticks from a fresh start five
//! times, keeping each tick's fastest time (the controller's own tail, without the machine's
//! interrupts), and the same with `jacobian = reuse_unstaged` (a stale factor rebuilt whole at the
//! next correction instead of refreshed in stages), side by side; and, first, a fixed workload
//! timed the same way (the machine's own tail). The Panda reads `../shared/robots/panda.urdf` and
//! is skipped, with a message, when it is absent.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use elude::avoidance::obstacle::motion::Pose;
use elude::control::{Controller, ControllerSettings, LimitSettings};
use elude::inverse::extended::Problem;
use elude::inverse::objective::{MinDisplacement, Objective};
use elude::inverse::solver::{JacobianPolicy, Settings, Status, WarmStart};
use elude::inverse::task::{Target, Task};

mod common;
use common::Arm;

/// A controller, its targets (one lap) and the obstacle poses.
struct Loop {
    c: Controller,
    targets: Vec<Target>,
    poses: Vec<Pose>,
    k: usize,
}

impl Loop {
    fn new(arm: Arm, obstacles: usize) -> Option<Loop> {
        Loop::with_policy(arm, obstacles, JacobianPolicy::Reuse)
    }

    /// [`Loop::new`] with the Jacobian policy `jacobian` (a reuse policy).
    fn with_policy(arm: Arm, obstacles: usize, jacobian: JacobianPolicy) -> Option<Loop> {
        Loop::with_limits(arm, obstacles, jacobian, LimitSettings::default())
    }

    /// [`Loop::with_policy`] with the joint limits `limits`.
    fn with_limits(
        arm: Arm,
        obstacles: usize,
        jacobian: JacobianPolicy,
        limits: LimitSettings,
    ) -> Option<Loop> {
        let chain = arm.chain()?;
        let q0 = arm.q0();
        let n = chain.dof();
        let mut objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap()).unwrap();
        let list = common::arm_obstacles(&chain, &q0, obstacles, common::ARM_PENALTY);
        let poses: Vec<Pose> = list.iter().map(|o| *o.pose()).collect();
        for (i, o) in list.into_iter().enumerate() {
            objective.push(1e-4, Box::new(o.for_obstacle(i))).unwrap();
        }
        Some(Loop::around(chain, &q0, objective, poses, "box", jacobian, limits))
    }

    /// The loop of `chain` from `q0` along the circle of the arm benchmarks (6-D pose, Newton with
    /// Jacobian reuse and the quadratic warm start), with the obstacles at `poses` named
    /// `<prefix><i>`.
    fn around(
        chain: elude::Chain,
        q0: &[f64],
        objective: Objective,
        poses: Vec<Pose>,
        prefix: &str,
        jacobian: JacobianPolicy,
        limits: LimitSettings,
    ) -> Loop {
        let (p0, r0) = common::tip(&chain, q0);
        let path = common::arm_path(&p0);
        let samples = path.samples(common::ARM_DT);
        let targets = (1..=samples)
            .map(|k| Target { position: path.position(k, common::ARM_DT), rotation: r0 })
            .collect();
        let settings = Settings { jacobian, warm_start: WarmStart::Quadratic, ..Settings::default() };
        let problem = Problem { chain, task: Task::Pose, objective };
        let c = Controller::new(problem, ControllerSettings::new(settings, limits, common::ARM_DT), q0)
            .unwrap()
            .with_obstacles(poses.iter().enumerate().map(|(i, p)| (format!("{prefix}{i}"), *p)));
        Loop { c, targets, poses, k: 0 }
    }

    /// The Panda loop with the 10 obstacles as closest-point constraints (their even superquadric of
    /// power 2 is a sphere, a quadric) on the arm's capsules: the segment model (`collision =
    /// false`) or the capsules of `panda_collision.urdf`, with self-collision (SRDF pairs skipped)
    /// when `self_collision`.
    fn whole_body(collision: bool, self_collision: bool) -> Option<Loop> {
        use elude::avoidance::arm::ArmGeometry;
        use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
        use elude::avoidance::obstacle::motion::Static;
        use elude::avoidance::obstacle::superquadric::Superquadric;
        use elude::avoidance::self_collision::{PairFilter, SelfCollision};
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/robots");
        let file = dir.join("panda_collision.urdf");
        if !file.exists() {
            return None;
        }
        let chain =
            elude::model::urdf::load_file(&file, Some("panda_link0"), Some("panda_hand_tcp"), &[]).ok()?;
        let q0 = Arm::Panda.q0();
        let n = chain.dof();
        let geometry = if collision {
            let parts = elude::model::bodies::load_bodies_file(&file, &chain, &[]).ok()?;
            ArmGeometry::collision(&chain, &parts).ok()?
        } else {
            let radii: Vec<f64> = (0..n).map(|k| chain.link_radius(k).unwrap_or(0.05)).collect();
            ArmGeometry::segments(&chain, &radii)
        };
        let capsules: std::sync::Arc<[_]> = geometry.capsules().into();
        let mut objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap()).unwrap();
        let list = common::arm_obstacles(&chain, &q0, 10, common::ARM_PENALTY);
        let poses: Vec<Pose> = list.iter().map(|o| *o.pose()).collect();
        for (i, p) in poses.iter().enumerate() {
            let o = ObstacleConstraint::on_capsules(
                format!("ball{i}"),
                ConstraintKind::ClosestPoint(geometry.moving_capsules()),
                Superquadric::Sphere { r: 0.06 },
                0.05,
                MarginMode::Inflate,
                elude::avoidance::penalty::Penalty::LimitedInternal { h0: -0.5 },
                std::sync::Arc::new(Static(*p)),
                capsules.clone(),
                n,
                None,
            )
            .ok()?;
            objective.push(1e-4, Box::new(o.for_obstacle(i))).unwrap();
        }
        if self_collision {
            let srdf = elude::model::srdf::load_srdf(
                dir.join("example-robot-data/robots/panda_description/srdf/panda.srdf"),
            )
            .ok()?;
            let term = SelfCollision::new(
                &geometry,
                &PairFilter::new(Some(&srdf), &[]),
                0.01,
                elude::avoidance::penalty::Penalty::LimitedInternal { h0: -0.02 },
            )
            .ok()?;
            objective.push(1e-4, Box::new(term)).unwrap();
        }
        Some(Loop::around(
            chain,
            &q0,
            objective,
            poses,
            "ball",
            JacobianPolicy::Reuse,
            LimitSettings::default(),
        ))
    }

    fn tick(&mut self) -> elude::control::Tick {
        for (i, p) in self.poses.iter().enumerate() {
            self.c.set_obstacle_pose(i, p, None).unwrap();
        }
        let t = self.c.step(&self.targets[self.k % self.targets.len()]);
        self.k += 1;
        t
    }
}

/// What a tick did, for [`split`]: 0 no correction, 1 chord steps only, 2 `J_e` rebuilt, 3 limited,
/// 4 a stage of a staged `J_e` refresh (besides chord steps or none).
fn kind(t: &elude::control::Tick) -> usize {
    if t.limited.any() {
        3
    } else if t.report.jacobians > 0 {
        2
    } else if t.report.refresh_stage > 0 {
        4
    } else if t.report.iterations > 0 {
        1
    } else {
        0
    }
}

/// The percentiles of `times` [µs] by the kind of tick (`ELUDE_TAIL_SPLIT=1`).
fn split(times: &[f64], kinds: &[usize]) {
    let of = |kind: usize| -> Vec<f64> {
        times.iter().zip(kinds).filter(|(_, k)| **k == kind).map(|(t, _)| *t).collect()
    };
    for (name, mut v) in [
        ("plain", of(0)),
        ("chord steps", of(1)),
        ("J_e rebuilt", of(2)),
        ("limited", of(3)),
        ("refresh stage", of(4)),
    ] {
        v.sort_by(f64::total_cmp);
        if !v.is_empty() {
            let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
            eprintln!(
                "  {name}: {} ticks, p50 {:.2} p99 {:.2} p99.9 {:.2} max {:.2}",
                v.len(),
                q(0.5),
                q(0.99),
                q(0.999),
                v[v.len() - 1]
            );
        }
    }
}

fn tails(id: &str, lp: &mut Loop, ticks: usize) {
    let mut times = Vec::with_capacity(ticks);
    let mut kinds = Vec::with_capacity(ticks);
    let (mut converged, mut limited, mut worst) = (0usize, 0usize, 0.0f64);
    let (mut iterations, mut jacobians, mut position, mut velocity) = (0usize, 0usize, 0usize, 0usize);
    for _ in 0..ticks {
        let start = Instant::now();
        let t = black_box(lp.tick());
        times.push(start.elapsed().as_secs_f64() * 1e6);
        kinds.push(kind(&t));
        converged += (t.status == Status::Converged) as usize;
        limited += t.limited.any() as usize;
        position += t.limited.position as usize;
        velocity += t.limited.velocity as usize;
        iterations += t.report.iterations;
        jacobians += t.report.jacobians;
        worst = worst.max(t.error.position);
    }
    if std::env::var("ELUDE_TAIL_SPLIT").is_ok() {
        split(&times, &kinds);
    }
    times.sort_by(f64::total_cmp);
    let q = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    eprintln!(
        "{id}: {ticks} ticks: p50 {:.2} µs, p99 {:.2} µs, p99.9 {:.2} µs, max {:.2} µs; p99.9/p50 {:.2}; {converged} converged, {limited} limited ({position} position, {velocity} velocity), {:.3} corrections and {:.3} J_e per tick, largest tip error {worst:.2e} m",
        q(0.5),
        q(0.99),
        q(0.999),
        times[times.len() - 1],
        q(0.999) / q(0.5),
        iterations as f64 / ticks as f64,
        jacobians as f64 / ticks as f64,
    );
}

/// The machine's own tail: a fixed workload (forward kinematics of arm7, repeated to about the
/// controller's median) timed one call at a time like the ticks. Its p99.9/p50 is what timer
/// interrupts and scheduling alone add on this machine.
fn floor(ticks: usize, target_us: f64) {
    let chain = elude::model::robots::arm7();
    let q = [0.1, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0];
    let mut frames = vec![elude::kinematics::forward::Frame::default(); 8];
    let start = Instant::now();
    for _ in 0..1000 {
        elude::kinematics::forward::forward(&chain, black_box(&q), &mut frames);
    }
    let per = start.elapsed().as_secs_f64() * 1e6 / 1000.0;
    let reps = ((target_us / per).round() as usize).max(1);
    let mut times = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        let start = Instant::now();
        for _ in 0..reps {
            elude::kinematics::forward::forward(&chain, black_box(&q), &mut frames);
        }
        black_box(&frames);
        times.push(start.elapsed().as_secs_f64() * 1e6);
    }
    times.sort_by(f64::total_cmp);
    let q = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    eprintln!(
        "machine floor (fixed workload): {ticks} calls: p50 {:.2} µs, p99 {:.2} µs, p99.9 {:.2} µs, max {:.2} µs; p99.9/p50 {:.2}",
        q(0.5),
        q(0.99),
        q(0.999),
        times[times.len() - 1],
        q(0.999) / q(0.5)
    );
}

fn controller(c: &mut Criterion) {
    floor(100_000, 3.7);
    for arm in [Arm::Arm7, Arm::Panda] {
        let Some(mut lp) = Loop::new(arm, 10) else {
            common::panda_missing("controller/panda");
            continue;
        };
        let id = format!("{}/10", arm.name());
        bench_ticks(c, &id, &mut lp);
        tails(&format!("controller/{id}"), &mut lp, 100_000);
        intrinsic(&format!("controller/{id}"), || Loop::new(arm, 10).unwrap(), 100_000, 5);
        // Side by side: the four limits of a Franka (its published acceleration and jerk limits
        // beside the URDF's velocity limits) against the velocity limits alone.
        let four = || Loop::with_limits(arm, 10, JacobianPolicy::Reuse, franka_rates()).unwrap();
        bench_ticks(c, &format!("{id}/four_limits"), &mut four());
        intrinsic(&format!("controller/{id}/four_limits"), four, 100_000, 5);
        // Side by side: a stale factor rebuilt whole at the next correction instead of in stages.
        intrinsic(
            &format!("controller/{id} (jacobian = reuse_unstaged)"),
            || Loop::with_policy(arm, 10, JacobianPolicy::ReuseUnstaged).unwrap(),
            100_000,
            5,
        );
    }
    // The whole body, side by side: closest-point constraints on the segment capsules, on the
    // collision capsules of panda_collision.urdf, and with self-collision on.
    for (name, collision, self_collision) in
        [("segments", false, false), ("collision", true, false), ("collision+self", true, true)]
    {
        let Some(mut lp) = Loop::whole_body(collision, self_collision) else {
            common::panda_missing("controller/panda_body");
            return;
        };
        let id = format!("panda_body/10/{name}");
        bench_ticks(c, &id, &mut lp);
        tails(&format!("controller/{id}"), &mut lp, 20_000);
    }
}

/// Franka's published acceleration \[rad/s²\] and jerk \[rad/s³\] limits, with the URDF's velocity
/// limits.
fn franka_rates() -> LimitSettings {
    LimitSettings {
        acceleration: Some(vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]),
        jerk: Some(vec![7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]),
        ..LimitSettings::default()
    }
}

/// Criterion's figure of one tick of `lp`, as `controller/<id>`.
fn bench_ticks(c: &mut Criterion, id: &str, lp: &mut Loop) {
    let mut g = c.benchmark_group("controller");
    g.bench_function(id, |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                black_box(lp.tick());
            }
            start.elapsed()
        })
    });
    g.finish();
}

/// The controller's own tail: the loop is deterministic (same inputs, same work at every tick), so
/// `runs` fresh runs of `ticks` ticks are timed tick by tick and each tick keeps its fastest time;
/// an interrupt or a preemption then only shows if it hit the same tick in every run. Prints the
/// percentiles of those per-tick minima.
fn intrinsic(id: &str, make: impl Fn() -> Loop, ticks: usize, runs: usize) {
    let mut best = vec![f64::INFINITY; ticks];
    let mut kinds = vec![0; ticks];
    for _ in 0..runs {
        let mut lp = make();
        for (b, k) in best.iter_mut().zip(kinds.iter_mut()) {
            let start = Instant::now();
            let t = black_box(lp.tick());
            *b = b.min(start.elapsed().as_secs_f64() * 1e6);
            *k = kind(&t);
        }
    }
    if std::env::var("ELUDE_TAIL_SPLIT").is_ok() {
        split(&best, &kinds);
    }
    best.sort_by(f64::total_cmp);
    let q = |p: f64| best[((best.len() - 1) as f64 * p).round() as usize];
    eprintln!(
        "{id}: per-tick minimum of {runs} runs ({ticks} ticks): p50 {:.2} µs, p99 {:.2} µs, p99.9 {:.2} µs, max {:.2} µs; p99.9/p50 {:.2}",
        q(0.5),
        q(0.99),
        q(0.999),
        best[best.len() - 1],
        q(0.999) / q(0.5)
    );
}

fn config() -> Criterion {
    Criterion::default().configure_from_args().measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = controller
}
criterion_main!(benches);
