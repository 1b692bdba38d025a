//! Faults in a control loop: a non-finite obstacle pose, an obstacle teleported inside the arm, a
//! sensor dropout, a target jump and a target out of reach. None panics, no command is NaN, the
//! limits hold at every tick, and the tick reports the cause.

use elude::avoidance::obstacle::motion::Pose;
use elude::control::{Controller, ControllerSettings, Tick};
use elude::inverse::solver::Status;
use elude::inverse::task::Target;
use elude::kinematics::forward::tip_pose;
use elude::scalar::Vec3;

/// arm7 holding a 6-D pose beside a sphere (also the loop of `tests/no_alloc.rs`).
const SCENE: &str = include_str!("data/arm7_sphere_loop.toml");

struct Rig {
    c: Controller,
    tip: Target,
    q_prev: Vec<f64>,
}

impl Rig {
    fn new() -> Rig {
        let file = elude::runs::scenario::ScenarioFile::parse(SCENE, "faults", None).unwrap();
        let built = file.resolve(None).unwrap().build().unwrap();
        let monitor = built.scene.monitor(&built.problem.chain).unwrap().unwrap();
        let tip = tip_pose(&built.problem.chain, &built.q0).unwrap();
        let settings = ControllerSettings::new(built.settings, built.limits.clone(), built.dt);
        let c = Controller::new(built.problem, settings, &built.q0).unwrap().with_scene(&built.scene);
        let (c, obs) = c.with_monitor(Box::new(monitor));
        assert!(obs.clearance.unwrap() > 0.1);
        Rig { c, tip: Target { position: tip.p, rotation: tip.r }, q_prev: built.q0 }
    }

    /// One tick, with the invariants checked.
    fn tick(&mut self, target: &Target) -> Tick {
        let t = self.c.step(target);
        let b = self.c.bounds();
        let dt = self.c.dt();
        for (i, q) in self.c.q().iter().enumerate() {
            assert!(q.is_finite(), "tick {}: q[{i}] = {q}", t.k);
            assert!(*q >= b.lower[i] && *q <= b.upper[i], "tick {}: q[{i}] = {q}", t.k);
            assert!(
                (q - self.q_prev[i]).abs() <= b.velocity[i] * dt * (1.0 + 1e-12),
                "tick {}: joint {i}",
                t.k
            );
        }
        assert!(t.error.position.is_finite() && t.error.orientation.is_finite());
        self.q_prev.copy_from_slice(self.c.q());
        t
    }

    fn at(&self, offset: Vec3<f64>) -> Target {
        let mut t = self.tip;
        for a in 0..3 {
            t.position[a] += offset[a];
        }
        t
    }
}

fn ball(xyz: Vec3<f64>) -> Pose {
    Pose { rotation: elude::scalar::IDENTITY, translation: xyz }
}

#[test]
fn a_non_finite_obstacle_pose_is_refused_and_the_last_one_kept() {
    let mut r = Rig::new();
    let target = r.tip;
    r.c.set_obstacle_pose_by_name("ball", &ball([0.3, -0.4, 0.9]), None).unwrap();
    r.tick(&target);
    let before = r.c.obstacle_poses()[0];
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let err = r.c.set_obstacle_pose(0, &ball([bad, 0.0, 0.0]), None).unwrap_err();
        assert!(err.to_string().contains("ball"), "{err}");
        let mut skew = ball([0.3, -0.4, 0.9]);
        skew.rotation[0][0] = 2.0;
        assert!(r.c.set_obstacle_pose(0, &skew, None).is_err());
        let t = r.tick(&target);
        assert_eq!(r.c.obstacle_poses()[0], before);
        assert_eq!(t.status, Status::Converged);
    }
    assert!(r.c.set_obstacle_pose(7, &ball([0.0; 3]), None).is_err());
    assert!(r.c.set_obstacle_pose_by_name("wall", &ball([0.0; 3]), None).is_err());
}

#[test]
fn an_obstacle_teleported_inside_the_arm_is_reported_and_the_limits_hold() {
    let mut r = Rig::new();
    let target = r.tip;
    for _ in 0..10 {
        r.tick(&target);
    }
    // Onto the middle of the forearm (between joints 4 and 6).
    let f = r.c.frames();
    let inside: Vec3<f64> = std::array::from_fn(|a| 0.5 * (f[3].p[a] + f[5].p[a]));
    r.c.set_obstacle_pose(0, &ball(inside), None).unwrap();
    let (mut collided, mut obstructed) = (0, 0);
    for _ in 0..500 {
        let t = r.tick(&target);
        collided += t.faults.collision as usize;
        obstructed += (t.status == Status::Obstructed) as usize;
        assert!(t.status != Status::Stalled, "the cause is named, not the symptom: {t:?}");
    }
    assert!(collided > 0, "the monitor reports the collision");
    assert!(obstructed > 0, "the status names the obstacle");
}

#[test]
fn a_sensor_dropout_is_reported_stale_and_the_last_pose_held() {
    let mut r = Rig::new();
    let target = r.tip;
    let twist = elude::control::Twist { linear: [0.0, 0.2, 0.0], angular: [0.0; 3] };
    r.c.set_obstacle_pose(0, &ball([0.3, -0.6, 0.9]), Some(&twist)).unwrap();
    let mut stale_from = None;
    for k in 1..=600 {
        let t = r.tick(&target);
        if t.faults.obstacle_stale && stale_from.is_none() {
            stale_from = Some(k);
        }
    }
    // Default timeout 0.1 s: stale from the 101st tick on; extrapolated 0.2 m/s × 0.1 s, then held.
    assert_eq!(stale_from, Some(101));
    let y = r.c.obstacle_poses()[0].translation[1];
    approx::assert_relative_eq!(y, -0.6 + 0.02, epsilon = 1e-12);
    // A fresh measurement clears the fault.
    r.c.set_obstacle_pose(0, &ball([0.3, -0.6, 0.9]), None).unwrap();
    assert!(!r.tick(&target).faults.obstacle_stale);
}

#[test]
fn a_target_jump_lags_within_the_limits_then_tracking_resumes() {
    let mut r = Rig::new();
    let jump = r.at([-0.2, 0.2, 0.1]);
    let mut lagging = 0;
    let mut last = None;
    for _ in 0..2000 {
        let t = r.tick(&jump);
        lagging += (t.status == Status::Lagging || t.status == Status::Unreachable) as usize;
        last = Some(t);
    }
    let last = last.unwrap();
    assert!(lagging > 20, "a 0.3 m jump cannot be done in one tick: {lagging}");
    assert_eq!(last.status, Status::Converged);
    assert!(last.error.position < 1e-6 && last.error.orientation < 1e-6, "{:?}", last.error);
}

#[test]
fn a_target_out_of_reach_is_unreachable_and_tracking_resumes_when_it_returns() {
    let mut r = Rig::new();
    let far = r.at([2.0, 1.0, 0.5]);
    let mut unreachable = 0;
    let mut errors = vec![];
    for _ in 0..1500 {
        let t = r.tick(&far);
        unreachable += (t.status == Status::Unreachable) as usize;
        errors.push(t.error.position);
    }
    assert!(unreachable > 1000, "{unreachable}");
    // The tip went towards the target (it is at least 1.9 m away at the start) and settled.
    assert!(errors[1499] < errors[0] - 0.2, "{} → {}", errors[0], errors[1499]);
    assert!((errors[1499] - errors[1400]).abs() < 1e-2, "settled: {} {}", errors[1400], errors[1499]);
    // At rest there, not chattering between two stretched configurations at the velocity limits.
    let qd = r.c.qd().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(qd < 1e-3, "joint speed {qd} rad/s at the nearest reachable point");
    let home = r.tip;
    let mut last = None;
    for _ in 0..4000 {
        last = Some(r.tick(&home));
    }
    let last = last.unwrap();
    assert_eq!(last.status, Status::Converged, "{last:?}");
    assert!(last.error.position < 1e-6);
}

#[test]
fn a_non_finite_target_is_refused_and_the_last_one_kept() {
    let mut r = Rig::new();
    let good = r.at([0.0, 0.01, 0.0]);
    for _ in 0..200 {
        r.tick(&good);
    }
    let q = r.c.q().to_vec();
    let mut bad = good;
    bad.position[1] = f64::NAN;
    let t = r.tick(&bad);
    assert!(t.faults.target_refused);
    assert_eq!(t.status, Status::TargetRefused, "the status names the refused target");
    for (a, b) in r.c.q().iter().zip(&q) {
        assert!((a - b).abs() < 1e-6);
    }
    let mut skew = good;
    skew.rotation[1][1] = 0.5;
    assert!(r.tick(&skew).faults.target_refused);
    // A mirrored frame (one axis flipped, det = −1) is orthonormal but not a rotation.
    let mut mirrored = good;
    for row in mirrored.rotation.iter_mut() {
        row[2] = -row[2];
    }
    let t = r.tick(&mirrored);
    assert!(t.faults.target_refused && t.status == Status::TargetRefused, "{t:?}");
    for (a, b) in r.c.q().iter().zip(&q) {
        assert!((a - b).abs() < 1e-6, "the last valid target is kept");
    }
}

/// The target's twist, when the loop gives it, predicts the first iterate: with the previous-solution
/// warm start (no extrapolation), the first-iterate residual along a moving target falls tenfold.
#[test]
fn a_target_velocity_predicts_the_first_iterate() {
    let first_residuals = |with_velocity: bool| -> f64 {
        let mut r = Rig::new();
        let mut initial = vec![];
        for k in 1..=400 {
            let t = k as f64 * 1e-3;
            let w = 2.0 * std::f64::consts::PI * 0.5;
            let target = r.at([0.0, 0.05 * (w * t).sin(), 0.0]);
            let v = [0.0, 0.05 * w * (w * t).cos(), 0.0, 0.0, 0.0, 0.0];
            // A fresh start each tick (no extrapolation history): a reset keeps q.
            let q = r.c.q().to_vec();
            r.c.reset(&q).unwrap();
            let tick =
                if with_velocity { r.c.step_with_velocity(&target, Some(&v)) } else { r.c.step(&target) };
            initial.push(tick.report.initial_residual);
        }
        initial.sort_by(f64::total_cmp);
        initial[initial.len() / 2]
    };
    let (plain, predicted) = (first_residuals(false), first_residuals(true));
    eprintln!("median first-iterate residual: {plain:.3e} without, {predicted:.3e} with the target velocity");
    assert!(predicted < 0.1 * plain, "{predicted:e} vs {plain:e}");
}
