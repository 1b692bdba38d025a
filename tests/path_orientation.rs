//! Orientation along paths: geodesic (slerp) interpolation on lines and timed `poses` knots, their
//! continuity and knots, scenario keys and their errors, and a 6-D `poses` run on arm7 tracked to 1e-6.

mod common;

use approx::assert_relative_eq;
use elude::control::path::{Path, Profile, slerp, trapezoid};
use elude::inverse::task::orientation_error;
use elude::kinematics::forward::tip_pose;
use elude::runs::scenario::ScenarioFile;
use elude::scalar::{Mat3, Vec3, rpy_matrix};
use rand::Rng;

/// The angle [rad] between two rotations, `‖log(a bᵀ)‖`.
fn angle(a: &Mat3<f64>, b: &Mat3<f64>) -> f64 {
    let e = orientation_error(a, b);
    (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
}

/// The angle from the trace, independent of the quaternion code: `acos((tr(aᵀb) − 1)/2)`.
fn trace_angle(a: &Mat3<f64>, b: &Mat3<f64>) -> f64 {
    let tr: f64 = (0..3).map(|i| (0..3).map(|l| a[l][i] * b[l][i]).sum::<f64>()).sum();
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

fn dist(a: &Vec3<f64>, b: &Vec3<f64>) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn random_rotation(rng: &mut impl Rng) -> Mat3<f64> {
    rpy_matrix([rng.random_range(-3.1..3.1), rng.random_range(-1.5..1.5), rng.random_range(-3.1..3.1)])
}

fn line(r0: Mat3<f64>, r1: Mat3<f64>) -> Path {
    Path::Line {
        from: [0.5, 0.0, 0.3],
        to: [0.4, 0.2, 0.5],
        duration: 2.0,
        accel: 0.25,
        decel: 0.25,
        orientation: Some([r0, r1]),
    }
}

#[test]
fn slerp_is_the_geodesic_the_short_way() {
    let mut rng = common::rng(11);
    for _ in 0..500 {
        let (r0, r1) = (random_rotation(&mut rng), random_rotation(&mut rng));
        let theta = angle(&r0, &r1);
        assert_relative_eq!(theta, trace_angle(&r0, &r1), epsilon = 1e-7);
        assert!(theta <= std::f64::consts::PI);
        assert_eq!(slerp(&r0, &r1, 0.0), r0);
        assert_eq!(slerp(&r0, &r1, 1.0), r1);
        for s in [0.1, 0.25, 0.5, 0.8, 0.97] {
            let r = slerp(&r0, &r1, s);
            // on the geodesic: the angles to both ends add up to the total, in proportion s
            assert_relative_eq!(trace_angle(&r0, &r), s * theta, epsilon = 1e-7);
            assert_relative_eq!(trace_angle(&r, &r1), (1.0 - s) * theta, epsilon = 1e-7);
            assert_relative_eq!(angle(&r0, &r), s * theta, epsilon = 1e-9);
        }
    }
}

#[test]
fn line_orientation_ends_exactly_and_is_the_geodesic_midpoint_halfway() {
    let (r0, r1) = (rpy_matrix([0.3, -0.4, 1.2]), rpy_matrix([-0.5, 0.6, -1.7]));
    let path = line(r0, r1);
    path.validate().unwrap();
    let dt = 1e-3;
    let last = path.samples(dt);
    assert_eq!(last, 2000);
    assert_eq!(path.rotation(0, dt), Some(r0));
    assert_eq!(path.rotation(last, dt), Some(r1));
    // symmetric trapezoid: s(T/2) = 1/2
    let mid = path.rotation(last / 2, dt).unwrap();
    let total = angle(&r0, &r1);
    assert!(total > 2.0, "a large rotation: {total}");
    assert_relative_eq!(angle(&r0, &mid), angle(&mid, &r1), epsilon = 1e-12);
    assert_relative_eq!(angle(&r0, &mid), total / 2.0, epsilon = 1e-12);
    // the position moves with the same fraction
    let p = path.position(last / 2, dt);
    assert_relative_eq!(p[2], 0.4, epsilon = 1e-12);
    // no orientation: None
    let Path::Line { from, to, duration, accel, decel, .. } = path else { unreachable!() };
    let plain = Path::Line { from, to, duration, accel, decel, orientation: None };
    assert!(!plain.prescribes_orientation());
    assert_eq!(plain.rotation(5, dt), None);
}

#[test]
fn line_orientation_is_continuous_within_the_profile_speed() {
    let mut rng = common::rng(3);
    let dt = 1e-3;
    for _ in 0..20 {
        let (r0, r1) = (random_rotation(&mut rng), random_rotation(&mut rng));
        let (duration, accel, decel) = (1.5, 0.3, 0.2);
        let path = Path::Line {
            from: [0.0; 3],
            to: [0.1, 0.0, 0.0],
            duration,
            accel,
            decel,
            orientation: Some([r0, r1]),
        };
        let vmax = 1.0 / (duration * (1.0 - 0.5 * (accel + decel)));
        let bound = angle(&r0, &r1) * vmax * dt;
        let mut prev = path.rotation(0, dt).unwrap();
        let mut widest: f64 = 0.0;
        for k in 1..=path.samples(dt) + 3 {
            let r = path.rotation(k, dt).unwrap();
            let step = angle(&prev, &r);
            assert!(step <= bound * (1.0 + 1e-6) + 1e-12, "k = {k}: {step} > {bound}");
            // and the step equals the geodesic length of the fraction's increment
            let ds = trapezoid(k as f64 * dt, duration, accel, decel)
                - trapezoid((k - 1) as f64 * dt, duration, accel, decel);
            assert_relative_eq!(step, ds * angle(&r0, &r1), epsilon = 1e-9);
            widest = widest.max(step);
            prev = r;
        }
        assert!(widest > 0.9 * bound, "the bound is tight at cruise: {widest} vs {bound}");
    }
}

fn knots() -> (Vec<f64>, Vec<Vec3<f64>>, Vec<Mat3<f64>>) {
    let times = vec![0.0, 0.25, 0.6, 1.0];
    let points = vec![[0.5, 0.0, 0.3], [0.55, 0.05, 0.3], [0.5, 0.1, 0.35], [0.45, 0.0, 0.4]];
    let rotations = vec![
        rpy_matrix([0.0, 0.0, 0.0]),
        rpy_matrix([0.4, 0.0, 0.2]),
        rpy_matrix([0.4, -0.5, 1.0]),
        rpy_matrix([-0.2, 0.1, 2.5]),
    ];
    (times, points, rotations)
}

fn poses(profile: Profile) -> Path {
    let (times, points, rotations) = knots();
    Path::Poses { times, points, rotations: Some(rotations), profile }
}

#[test]
fn poses_hit_every_knot_at_its_time_and_hold_the_last() {
    let dt = 1e-3;
    let (times, points, rotations) = knots();
    for profile in [Profile::Linear, Profile::Smooth] {
        let path = poses(profile);
        path.validate().unwrap();
        assert_eq!(path.duration(dt), 1.0);
        assert_eq!(path.samples(dt), 1000);
        for (i, t) in times.iter().enumerate() {
            let k = (t / dt).round() as usize;
            let p = path.position(k, dt);
            let r = path.rotation(k, dt).unwrap();
            assert!(dist(&p, &points[i]) <= 1e-12, "{profile:?} knot {i}: {p:?}");
            assert!(angle(&r, &rotations[i]) <= 1e-12, "{profile:?} knot {i}");
        }
        assert_eq!(path.rotation(0, dt), Some(rotations[0]));
        assert_eq!(path.position(0, dt), points[0]);
        for k in [1000, 1001, 5000] {
            assert_eq!(path.position(k, dt), points[3]);
            assert_eq!(path.rotation(k, dt), Some(rotations[3]));
        }
        // orientation continuous: per segment within θᵢ · max slope / (tᵢ₊₁ − tᵢ) · dt
        let mut prev = path.rotation(0, dt).unwrap();
        for k in 1..=1000 {
            let t = k as f64 * dt;
            let i = times.partition_point(|&ti| ti < t).clamp(1, 3) - 1;
            let rate =
                angle(&rotations[i], &rotations[i + 1]) * profile.max_slope() / (times[i + 1] - times[i]);
            let r = path.rotation(k, dt).unwrap();
            let step = angle(&prev, &r);
            assert!(step <= rate * dt * (1.0 + 1e-6) + 1e-12, "{profile:?} k = {k}: {step}");
            prev = r;
        }
    }
}

#[test]
fn smooth_profile_stops_at_the_knots_and_linear_does_not() {
    let (times, points, rotations) = knots();
    let smooth = poses(Profile::Smooth);
    let linear = poses(Profile::Linear);
    for h in [1e-3, 1e-4, 1e-5] {
        // interior knots, central differences with step h = dt
        for i in 1..3 {
            let k = (times[i] / h).round() as usize;
            let v = |path: &Path| {
                let (a, b) = (path.position(k - 1, h), path.position(k + 1, h));
                dist(&a, &b) / (2.0 * h)
            };
            let w = |path: &Path| {
                angle(&path.rotation(k - 1, h).unwrap(), &path.rotation(k + 1, h).unwrap()) / (2.0 * h)
            };
            // |p(tᵢ ± h) − p(tᵢ)| ≤ 3 |Δp| (h/T)² per side (s'' ≤ 6/T²): the estimate is O(h)
            let seg = |j: usize| (dist(&points[j], &points[j + 1]), times[j + 1] - times[j]);
            let ang = |j: usize| (angle(&rotations[j], &rotations[j + 1]), times[j + 1] - times[j]);
            let ((d0, t0), (d1, t1)) = (seg(i - 1), seg(i));
            let ((a0, _), (a1, _)) = (ang(i - 1), ang(i));
            let c_pos = 1.5 * (d0 / (t0 * t0) + d1 / (t1 * t1));
            let c_rot = 1.5 * (a0 / (t0 * t0) + a1 / (t1 * t1));
            assert!(v(&smooth) <= c_pos * h * (1.0 + 1e-6), "knot {i}, h = {h}: {} m/s", v(&smooth));
            assert!(w(&smooth) <= c_rot * h * (1.0 + 1e-6), "knot {i}, h = {h}: {} rad/s", w(&smooth));
            // the linear profile passes the knot at (the mean of) its segment speeds
            assert!(v(&linear) >= 0.4 * (d0 / t0).min(d1 / t1), "knot {i}: {}", v(&linear));
        }
    }
    // and the smooth profile is C¹ mid-segment too: its peak speed is 3/2 of the linear one
    let k_mid = 425; // mid-segment of [0.25, 0.6] at dt = 1e-3
    let (dt, (d, t)) = (1e-3, (dist(&points[1], &points[2]), 0.35));
    let v = dist(&smooth.position(k_mid - 1, dt), &smooth.position(k_mid + 1, dt)) / (2.0 * dt);
    assert_relative_eq!(v, 1.5 * d / t, max_relative = 1e-4);
}

#[test]
fn bad_paths_built_in_code_are_errors_naming_the_field() {
    let (times, points, rotations) = knots();
    let with = |times: Vec<f64>, points: Vec<Vec3<f64>>, rotations: Option<Vec<Mat3<f64>>>| {
        Path::Poses { times, points, rotations, profile: Profile::Linear }.validate().unwrap_err().to_string()
    };
    let e = with(vec![0.1, 0.25, 0.6, 1.0], points.clone(), None);
    assert!(e.contains("path.points[0].t") && e.contains('0'), "{e}");
    let e = with(vec![0.0, 0.25, 0.25, 1.0], points.clone(), None);
    assert!(e.contains("path.points[2].t") && e.contains("increasing"), "{e}");
    let e = with(vec![0.0, f64::NAN, 0.6, 1.0], points.clone(), None);
    assert!(e.contains("path.points[1].t"), "{e}");
    let e = with(vec![0.0], vec![points[0]], None);
    assert!(e.contains("two knots"), "{e}");
    let e = with(times.clone(), points[..3].to_vec(), None);
    assert!(e.contains("path.points") && e.contains('4') && e.contains('3'), "{e}");
    let mut bad = points.clone();
    bad[2][1] = f64::INFINITY;
    let e = with(times.clone(), bad, None);
    assert!(e.contains("path.points[2].xyz[1]"), "{e}");
    let mut skew = rotations.clone();
    skew[1][0][0] = 1.5;
    let e = with(times.clone(), points.clone(), Some(skew));
    assert!(e.contains("path.points[1].rpy") && e.contains("rotation"), "{e}");
    let mirror = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
    let e = line(rotations[0], mirror).validate().unwrap_err().to_string();
    assert!(e.contains("path.to_rpy") && e.contains("det"), "{e}");
    // the tracker checks the path too
    let problem = elude::inverse::extended::Problem {
        chain: elude::model::robots::builtin("arm7").unwrap(),
        task: elude::inverse::task::Task::Pose,
        objective: elude::inverse::objective::Objective::new(),
    };
    let path = Path::Poses {
        times: vec![0.0, 0.0],
        points: points[..2].to_vec(),
        rotations: None,
        profile: Profile::Smooth,
    };
    let e = elude::control::tracker::Tracker::new(problem, Default::default(), path, 1e-3, &[0.0; 7], None)
        .unwrap_err();
    assert!(e.to_string().contains("path.points[1].t"), "{e}");
}

const BASE: &str = r#"
name = "t"
dt = 0.001
q0 = [-0.3, 0.7, 0.2, -1.5, 0.2, 0.8, 0.3]
[robot]
builtin = "arm7"
[task]
kind = "pose"
[[objective]]
kind = "min_displacement"
"#;

fn build_err(path: &str) -> String {
    build_err_with(BASE, path)
}

fn build_err_with(base: &str, path: &str) -> String {
    let text = format!("{base}\n[path]\n{path}\n");
    match ScenarioFile::parse(&text, "t", None).and_then(|f| f.resolve(None)).and_then(|s| s.build()) {
        Ok(_) => panic!("expected an error for {path}"),
        Err(e) => e.to_string(),
    }
}

const LINE: &str = r#"kind = "line"
from = [0.61, -0.07, 0.33]
to = [0.6, 0.0, 0.35]
duration = 1.0"#;

const POSES: &str = r#"kind = "poses"
points = [
  { t = 0.0, xyz = [0.61, -0.07, 0.33], rpy = [0.1, 0.2, 0.3] },
  { t = 0.5, xyz = [0.62, -0.05, 0.34], rpy = [0.1, 0.25, 0.3] },
  { t = 1.0, xyz = [0.62, -0.03, 0.35], rpy = [0.15, 0.25, 0.35] },
]"#;

#[test]
fn scenario_orientation_keys_build_and_bad_ones_name_the_field() {
    // good: both ends on a line, rpy on every knot (default profile linear), or on none
    for path in [format!("{LINE}\nfrom_rpy = [0.1, 0.2, 0.3]\nto_rpy = [0.2, 0.2, 0.3]"), POSES.to_string()] {
        let text = format!("{BASE}\n[path]\n{path}\n");
        let built = ScenarioFile::parse(&text, "t", None).unwrap().resolve(None).unwrap().build().unwrap();
        assert!(built.path.prescribes_orientation());
        assert_eq!(built.rotation, None);
        assert_relative_eq!(
            angle(&built.path.rotation(0, 1e-3).unwrap(), &rpy_matrix([0.1, 0.2, 0.3])),
            0.0,
            epsilon = 1e-15
        );
    }
    let none = POSES
        .replace(", rpy = [0.1, 0.2, 0.3]", "")
        .replace(", rpy = [0.1, 0.25, 0.3]", "")
        .replace(", rpy = [0.15, 0.25, 0.35]", "");
    let text = format!("{BASE}\n[path]\n{none}\nprofile = \"smooth\"\n");
    let built = ScenarioFile::parse(&text, "t", None).unwrap().resolve(None).unwrap().build().unwrap();
    assert!(!built.path.prescribes_orientation());
    assert!(matches!(built.path, Path::Poses { profile: Profile::Smooth, .. }));

    let e = build_err(&format!("{LINE}\nfrom_rpy = [0.1, 0.2, 0.3]"));
    assert!(e.contains("path.from_rpy") && e.contains("path.to_rpy") && e.contains("both"), "{e}");
    let e = build_err(&format!("{LINE}\nto_rpy = [0.1, 0.2, 0.3]"));
    assert!(e.contains("path.from_rpy") && e.contains("path.to_rpy"), "{e}");
    let e = build_err(&format!("{LINE}\nfrom_rpy = [0.1, nan, 0.3]\nto_rpy = [0.1, 0.2, 0.3]"));
    assert!(e.contains("path.from_rpy[1]") && e.contains("finite"), "{e}");
    let e = build_err(&POSES.replace(", rpy = [0.1, 0.25, 0.3]", ""));
    assert!(e.contains("path.points[1].rpy") && e.contains("every knot"), "{e}");
    let e = build_err(&POSES.replace("t = 0.0", "t = 0.1"));
    assert!(e.contains("path.points[0].t"), "{e}");
    let e = build_err(&POSES.replace("t = 1.0", "t = 0.5"));
    assert!(e.contains("path.points[2].t") && e.contains("increasing"), "{e}");
    let e = build_err(&POSES.replace("xyz = [0.62, -0.05, 0.34]", "xyz = [0.62, -0.05]"));
    assert!(e.contains("path.points[1].xyz") && e.contains("needs 3"), "{e}");
    let e = build_err(&POSES.replace("xyz = [0.62, -0.05, 0.34]", "xyz = [0.62, inf, 0.34]"));
    assert!(e.contains("path.points[1].xyz[1]"), "{e}");
    let e = build_err(&POSES.replace("rpy = [0.1, 0.25, 0.3]", "rpy = [0.1, nan, 0.3]"));
    assert!(e.contains("path.points[1].rpy[1]"), "{e}");
    let e = build_err(&format!("{POSES}\nprofile = \"cubic\""));
    assert!(e.contains("cubic") && e.contains("linear") && e.contains("smooth"), "{e}");
    let e = build_err(&POSES.replace("rpy = [0.1, 0.25, 0.3]", "rpy = [0.1, 0.25, 0.3], q = 1"));
    assert!(e.contains('q') && e.contains("rpy"), "{e}");
    // one orientation only: either in task.rpy or on the path
    let with_rpy = BASE.replace("kind = \"pose\"", "kind = \"pose\"\nrpy = [0.1, 0.2, 0.3]");
    let e = build_err_with(&with_rpy, POSES);
    assert!(e.contains("either in task.rpy or on the path"), "{e}");
    let position = BASE.replace("kind = \"pose\"", "kind = \"position\"");
    let e = build_err_with(&position, POSES);
    assert!(e.contains("pose") && e.contains("position"), "{e}");
    // planar: 2 coordinates, no orientation
    let planar = r#"
name = "p"
dt = 0.001
q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]
[robot]
builtin = "planar_4r"
[task]
kind = "planar"
[limits]
unbounded_velocity = true
"#;
    let text = format!(
        "{planar}\n[path]\nkind = \"poses\"\npoints = [{{ t = 0.0, xyz = [0.7, 0.77] }}, {{ t = 0.5, xyz = [0.72, 0.75] }}]\n"
    );
    let built = ScenarioFile::parse(&text, "p", None).unwrap().resolve(None).unwrap().build().unwrap();
    assert_eq!(built.path.position(500, 1e-3), [0.72, 0.75, 0.0]);
    let e = build_err_with(planar, &POSES.replace("xyz = [0.61, -0.07, 0.33]", "xyz = [0.61, -0.07]"));
    assert!(e.contains("pose") && e.contains("planar"), "{e}");
}

/// URDF roll, pitch, yaw of a rotation `R = Rz(y)·Ry(p)·Rx(r)` (away from pitch = ±π/2).
fn rpy_of(r: &Mat3<f64>) -> [f64; 3] {
    [r[2][1].atan2(r[2][2]), (-r[2][0]).asin(), r[1][0].atan2(r[0][0])]
}

#[test]
fn arm7_tracks_timed_poses_to_1e6() {
    let q0 = [-0.3, 0.7, 0.2, -1.5, 0.2, 0.8, 0.3];
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let tip = tip_pose(&chain, &q0).unwrap();
    let rpy0 = rpy_of(&tip.r);
    assert!(angle(&rpy_matrix(rpy0), &tip.r) < 1e-12);
    let p0 = tip.p;
    // slow knots near the start pose: a few centimetres and about 0.15 rad per second
    let knots = [
        (0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        (1.0, [0.03, -0.02, 0.02], [0.1, -0.08, 0.12]),
        (2.0, [0.0, -0.05, 0.04], [-0.05, 0.05, 0.25]),
        (3.0, [-0.02, 0.0, 0.01], [0.0, 0.1, 0.1]),
    ];
    let points: Vec<String> = knots
        .iter()
        .map(|(t, dp, dr)| {
            format!(
                "{{ t = {t:?}, xyz = [{:?}, {:?}, {:?}], rpy = [{:?}, {:?}, {:?}] }}",
                p0[0] + dp[0],
                p0[1] + dp[1],
                p0[2] + dp[2],
                rpy0[0] + dr[0],
                rpy0[1] + dr[1],
                rpy0[2] + dr[2]
            )
        })
        .collect();
    let text = format!(
        "name = \"arm7_poses\"\ndt = 0.001\nq0 = {q0:?}\n[robot]\nbuiltin = \"arm7\"\n[task]\nkind = \"pose\"\n\
         [[objective]]\nkind = \"min_displacement\"\n[path]\nkind = \"poses\"\nprofile = \"smooth\"\n\
         points = [{}]\n[variants.linear]\npath = {{ profile = \"linear\" }}\n",
        points.join(", ")
    );
    let file = ScenarioFile::parse(&text, "arm7_poses", None).unwrap();
    for variant in [None, Some("linear")] {
        let scenario = file.resolve(variant).unwrap();
        let out = elude::runs::suite::run(&scenario).unwrap();
        let s = &out.summary;
        eprintln!(
            "arm7_poses/{variant:?}: {} samples, iterations max {} mean {:.3}, ee_error_max {:.3e} m, orientation {:.3e} rad",
            s.samples, s.iterations_max, s.iterations_mean, s.ee_error_max, s.ee_orientation_error_max
        );
        assert_eq!(s.samples, 3000);
        assert!(s.converged_all, "{s:?}");
        assert!(s.ee_error_max <= 1e-6, "{s:?}");
        assert!(s.ee_orientation_error_max <= 1e-6, "{s:?}");
        // the recorded targets pass through the knots: the desired orientation (rotation vector of
        // R_d) at each knot time is the knot's
        let traj = &out.trajectory;
        for (t, dp, dr) in knots {
            let k = (t / 1e-3_f64).round() as usize;
            let xd = &traj.xd[k * 6..k * 6 + 6];
            let want = rpy_matrix([rpy0[0] + dr[0], rpy0[1] + dr[1], rpy0[2] + dr[2]]);
            let v = orientation_error(&want, &elude::scalar::IDENTITY);
            for a in 0..3 {
                assert_relative_eq!(xd[a], p0[a] + dp[a], epsilon = 1e-12);
                assert_relative_eq!(xd[3 + a], v[a], epsilon = 1e-9);
            }
        }
    }
}
