//! The scenarios of the safety suite: with the limits enforced, the commands keep the joint limits,
//! the arm keeps clear, and the tip tracks to 1e-6 wherever the limits let it (elsewhere the lag is
//! reported); the paper's unlimited method breaks the limits and the CLI says so. The Panda scenario
//! reads `../shared/robots/panda.urdf` and is skipped, with a message, when it is absent.

use std::process::Command;

use elude::runs::report::Summary;
use elude::runs::suite;

fn run(name: &str, variant: &str) -> suite::RunOutput {
    let s = suite::builtin(name).unwrap().resolve(Some(variant)).unwrap();
    suite::run(&s).unwrap()
}

/// Whether the built-in scenario `name`'s robot file is absent (the shared folder is not there);
/// says so when it is.
fn robot_missing(name: &str) -> bool {
    match suite::builtin(name).unwrap().missing_robot() {
        Some(missing) => {
            eprintln!("{name}: SKIPPED: {} not found (the shared folder is absent)", missing.display());
            true
        }
        None => false,
    }
}

/// The acceptance of an enforced run: limits kept, clear, and every sample converged to 1e-6 or a
/// reported lag.
fn assert_enforced(name: &str, s: &Summary) {
    assert!(s.limits_enforced, "{name}");
    assert!(s.qdot_ratio_max <= 1.0, "{name}: {s:?}");
    assert_eq!(s.position_limit_violations, 0, "{name}: {s:?}");
    assert!(s.clearance_min.unwrap() > 0.0, "{name}: {s:?}");
    assert!(s.ee_error_max_converged <= 1e-6, "{name}: {s:?}");
    let lagging = s.statuses.get("lagging").copied().unwrap_or(0);
    assert_eq!(s.not_converged, lagging, "{name}: {s:?}");
    assert!(s.ee_error_max <= 1e-6 || (lagging > 0 && s.task_lag_max >= s.ee_error_max), "{name}: {s:?}");
    assert!(s.limited_samples.any > 0, "{name}: the limits acted");
    assert_eq!(s.velocity_reversals, 0, "{name}: no chatter at the velocity limits: {s:?}");
}

/// Without enforcement the same path breaks the limits, and the CLI warns.
fn assert_paper_breaks_limits_and_warns(name: &str) {
    let s = run(name, "paper").summary;
    assert!(!s.limits_enforced);
    assert!(s.qdot_ratio_max > 1.0 && s.position_limit_violations > 0, "{name}: {s:?}");
    assert!(s.converged_all && s.ee_error_max <= 1e-6, "{name}: the paper's method tracks: {s:?}");
    let out = std::env::temp_dir().join(format!("elude-safe-{name}-{}", std::process::id()));
    let cli = Command::new(env!("CARGO_BIN_EXE_elude"))
        .args(["run", name, "--variant", "paper", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(cli.status.success());
    let stderr = String::from_utf8_lossy(&cli.stderr);
    assert!(stderr.contains("broke the joint limits") && stderr.contains("not enforced"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn arm7_pose_sphere_keeps_limits_and_clearance() {
    let avoid = run("arm7_pose_sphere", "avoid").summary;
    assert_enforced("arm7_pose_sphere/avoid", &avoid);
    assert_paper_breaks_limits_and_warns("arm7_pose_sphere");
    let free = run("arm7_pose_sphere", "no_avoid").summary;
    assert!(free.clearance_min.unwrap() < 0.0, "{free:?}");
}

#[test]
fn panda_pose_sphere_keeps_limits_and_clearance() {
    if robot_missing("panda_pose_sphere") {
        return;
    }
    let avoid = run("panda_pose_sphere", "avoid").summary;
    assert_enforced("panda_pose_sphere/avoid", &avoid);
    assert_paper_breaks_limits_and_warns("panda_pose_sphere");
    let free = run("panda_pose_sphere", "no_avoid").summary;
    assert!(free.clearance_min.unwrap() < 0.0, "{free:?}");
}

#[test]
fn a_jump_and_an_out_of_reach_stretch_stay_bounded() {
    let out = run("s3d_jump_reach", "avoid");
    let s = &out.summary;
    assert!(s.qdot_ratio_max <= 1.0 && s.position_limit_violations == 0, "{s:?}");
    assert!(s.statuses["lagging"] > 100 && s.statuses["unreachable"] > 500, "{:?}", s.statuses);
    let traj = &out.trajectory;
    assert!(traj.q.iter().all(|v| v.is_finite()));
    // Tracking resumes: the target is back at t = 3.5 s, the tip catches up within the velocity
    // limits, and the last half second is converged to the tolerance.
    let last = &traj.samples[traj.samples.len() - 500..];
    assert!(last.iter().all(|x| x.error.position < 1e-6), "tracking resumed");
    // Unlimited, the same path drives q far off.
    let paper = run("s3d_jump_reach", "paper");
    let far = paper.trajectory.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(far > 100.0 && paper.summary.qdot_ratio_max > 1.0, "{far}");
}

/// A pose target that jumps and turns the tool, under all four limits (Franka's rates): every
/// command within them, and the tip catches up and tracks to 1e-6 m within 1.7 s of the jump.
#[test]
fn a_jump_with_a_tool_turn_is_caught_up_within_the_four_limits() {
    let out = run("arm7_jump_turn", "limited");
    let s = &out.summary;
    assert!(s.limits_enforced && s.limits_given.acceleration == 7 && s.limits_given.jerk == 7, "{s:?}");
    assert!(s.qdot_ratio_max <= 1.0 && s.qddot_ratio_max <= 1.0 && s.qdddot_ratio_max <= 1.0, "{s:?}");
    assert_eq!(s.position_limit_violations, 0);
    assert_eq!(s.velocity_reversals, 0, "no chatter");
    let late: Vec<_> = out.trajectory.samples.iter().filter(|x| x.t >= 0.5 + 1.7).collect();
    assert!(!late.is_empty());
    for x in late {
        assert!(x.error.position <= 1e-6 && x.error.orientation <= 1e-6, "t = {}: {:?}", x.t, x.error);
    }
    assert!(s.statuses.get("lagging").copied().unwrap_or(0) > 0, "the jump is reported as lag");
    let paper = run("arm7_jump_turn", "paper").summary;
    assert!(paper.qddot_ratio_max > 1.0, "unlimited, the jump breaks the acceleration limits");
}

#[test]
fn a_sensed_sphere_is_avoided() {
    let s = run("s3d_sensed_sphere", "avoid").summary;
    assert_enforced("s3d_sensed_sphere/avoid", &s);
    let free = run("s3d_sensed_sphere", "no_avoid").summary;
    assert!(free.clearance_min.unwrap() < 0.0, "{free:?}");
}

/// A pose target with `rpy = [π, 0, 0]` (the tool pointing down): the recorded desired rotation
/// vector has length π (not the 4e-4 of a log map that loses its axis at π) and the run tracks to
/// 1e-6.
#[test]
fn a_tool_pointing_down_tracks_to_1e6() {
    let text = r#"
name = "down"
dt = 0.001
# The tip of arm7 at (0.5, 0, 0.45) with the rotation Rx(π), found by the controller itself.
q0 = [-0.5272716685815073, 0.41761703534238115, 0.6859632147583119, -1.6893596250049352, -0.28697049998766583, 1.1376144250765816, -2.903251418203138]
[robot]
builtin = "arm7"
[task]
kind = "pose"
rpy = [3.141592653589793, 0.0, 0.0]
[path]
kind = "line"
from = [0.5, 0.0, 0.45]
to = [0.5, 0.1, 0.4]
duration = 1.0
[[objective]]
kind = "min_displacement"
"#;
    let file = elude::runs::scenario::ScenarioFile::parse(text, "down", None).unwrap();
    let out = suite::run(&file.resolve(None).unwrap()).unwrap();
    let s = &out.summary;
    assert!(s.converged_all && s.ee_error_max <= 1e-6 && s.ee_orientation_error_max <= 1e-6, "{s:?}");
    let m = out.trajectory.m;
    for k in 0..out.trajectory.samples.len() {
        let r = &out.trajectory.xd[k * m + 3..k * m + 6];
        let angle = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        approx::assert_relative_eq!(angle, std::f64::consts::PI, epsilon = 1e-12);
    }
}

/// A ball that appears 0.01 m from the forearm, inside the 0.05 m margin, and keeps coming, with the
/// tool point held (position task), under Franka's acceleration and jerk limits: the arm evades
/// within every limit (no freeze, no collision, the clearance grows), the tip stays on the point,
/// and the verdict names the samples inside the margin; without avoidance the ball hits the arm.
fn assert_evades_inside_margin(name: &str) {
    let out = run(name, "franka");
    let s = &out.summary;
    assert!(s.limits_enforced && s.limits_given.acceleration == 7 && s.limits_given.jerk == 7, "{s:?}");
    assert!(
        s.qdot_ratio_max <= 1.0 && s.qddot_ratio_max <= 1.0 && s.qdddot_ratio_max <= 1.0,
        "{name}: {s:?}"
    );
    assert_eq!(s.position_limit_violations, 0, "{name}");
    assert!(s.clearance_min.unwrap() > 0.009, "{name}: {s:?}");
    assert_eq!(s.velocity_reversals, 0, "{name}: no chatter");
    let samples = &out.trajectory.samples;
    let first = samples[0].observation.clearance.unwrap();
    // No freeze: the arm moves away at once; 0.5 s in, it is well outside the margin.
    assert!(samples[100].observation.clearance.unwrap() > first, "{name}: the arm evades within 0.1 s");
    assert!(
        samples[500].observation.clearance.unwrap() > 0.05 + 0.05,
        "{name}: {:?}",
        samples[500].observation.clearance
    );
    let on_point = samples.iter().filter(|x| x.error.position <= 1e-6).count();
    assert!(
        on_point * 100 >= samples.len() * 95,
        "{name}: {on_point} of {} samples on the point",
        samples.len()
    );
    assert!(
        s.statuses.get("obstructed").copied().unwrap_or(0) > 0,
        "{name}: the start inside the margin is reported"
    );
    let free = run(name, "no_avoid").summary;
    assert!(free.clearance_min.unwrap() < 0.0, "{name}: without avoidance the ball hits: {free:?}");
}

#[test]
fn arm7_evades_a_ball_that_appears_inside_the_margin() {
    assert_evades_inside_margin("arm7_ball_inside_margin");
}

#[test]
fn panda_evades_a_ball_that_appears_inside_the_margin() {
    if robot_missing("panda_ball_inside_margin") {
        return;
    }
    assert_evades_inside_margin("panda_ball_inside_margin");
}

/// A target that runs out of reach at 0.6 m/s, holds there and comes back, under all four limits:
/// every command within them, the stretch reported as `unreachable`, every value finite.
fn assert_reaches_out_within_limits(name: &str) -> suite::RunOutput {
    let out = run(name, "franka");
    let s = &out.summary;
    assert!(s.limits_enforced && s.limits_given.acceleration == 7 && s.limits_given.jerk == 7, "{s:?}");
    assert!(
        s.qdot_ratio_max <= 1.0 && s.qddot_ratio_max <= 1.0 && s.qdddot_ratio_max <= 1.0,
        "{name}: {s:?}"
    );
    assert_eq!(s.position_limit_violations, 0, "{name}");
    assert!(s.statuses.get("unreachable").copied().unwrap_or(0) > 1000, "{name}: {:?}", s.statuses);
    assert!(out.trajectory.q.iter().all(|v| v.is_finite()), "{name}");
    let paper = run(name, "paper").summary;
    assert!(paper.qdot_ratio_max > 1.0, "{name}: unlimited, the stretch breaks the velocity limits");
    out
}

#[test]
fn arm7_reaches_out_within_the_four_limits_and_tracks_again() {
    let out = assert_reaches_out_within_limits("arm7_reach_out");
    let last = out.trajectory.samples.last().unwrap();
    assert!(last.error.position <= 1e-6, "tracking resumed: {:?}", last.error);
}

#[test]
fn panda_reaches_out_and_brakes_at_the_elbow_limit() {
    if robot_missing("panda_reach_out") {
        return;
    }
    let out = assert_reaches_out_within_limits("panda_reach_out");
    // Joint 4 (upper limit −0.0698 rad) straightens into its limit and stops there.
    let n = 7;
    let q4_max = out.trajectory.q.chunks(n).map(|q| q[3]).fold(f64::NEG_INFINITY, f64::max);
    assert!(q4_max <= -0.0698 && q4_max > -0.0698 - 1e-3, "{q4_max}");
}
