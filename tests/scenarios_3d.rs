//! The 3-D scenarios of the built-in suite (arm7): with avoidance the arm keeps clear of every
//! obstacle, keeps its joint limits (enforced) and tracks the path to 1e-6 wherever the limits let it
//! (elsewhere the tip lags within a millimetre, reported); without avoidance it collides; the inversion-free rule runs and its
//! iteration counts are reported. J_e of a 6-D pose problem with active obstacle terms equals central
//! finite differences of F.

mod common;

use elude::inverse::objective::SampleInfo;
use elude::inverse::task::Target;
use elude::runs::suite;

const SCENARIOS: [&str; 3] = ["s3d_moving_sphere", "s3d_pose_circle_box", "s3d_samples_multi"];

fn run(name: &str, variant: &str) -> suite::RunOutput {
    let s = suite::builtin(name).unwrap().resolve(Some(variant)).unwrap();
    suite::run(&s).unwrap()
}

#[test]
fn avoidance_keeps_clear_and_tracks_to_1e6() {
    for name in SCENARIOS {
        let s = run(name, "avoid").summary;
        eprintln!(
            "{name}/avoid: clearance_min {:?}, iterations max {} mean {:.3}, ee_error_max {:.3e} m, orientation {:.3e} rad",
            s.clearance_min, s.iterations_max, s.iterations_mean, s.ee_error_max, s.ee_orientation_error_max
        );
        assert!(s.clearance_min.unwrap() > 0.0, "{name}: {s:?}");
        assert_eq!(s.violated_samples, 0, "{name}: {s:?}");
        assert_safe_tracking(name, &s);
    }
}

/// Limits kept, N_max never hit, every sample either converged to 1e-6 or lagging behind the path
/// because of the limits (reported, and within 1 mm).
fn assert_safe_tracking(name: &str, s: &elude::runs::report::Summary) {
    assert!(s.limits_enforced);
    assert!(s.qdot_ratio_max <= 1.0, "{name}: {s:?}");
    assert_eq!(s.position_limit_violations, 0, "{name}: {s:?}");
    assert_eq!(s.nmax_hits, 0, "{name}: {s:?}");
    assert!(s.ee_error_max_converged <= 1e-6, "{name}: {s:?}");
    let lagging = s.statuses.get("lagging").copied().unwrap_or(0);
    assert_eq!(s.not_converged, lagging, "{name}: only lagging samples are not converged: {s:?}");
    if s.ee_error_max > 1e-6 {
        assert!(
            lagging > 0 && s.task_lag_max >= s.ee_error_max,
            "{name}: the largest error is a reported lag"
        );
    }
    assert!(s.task_lag_max < 1e-3, "{name}: {s:?}");
    if s.ee_orientation_error_max > 1e-6 {
        assert!(lagging > 0, "{name}: {s:?}");
    }
}

#[test]
fn without_avoidance_the_arm_collides() {
    for name in SCENARIOS {
        let s = run(name, "no_avoid").summary;
        eprintln!("{name}/no_avoid: clearance_min {:?}", s.clearance_min);
        assert!(s.clearance_min.unwrap() < 0.0, "{name}: {s:?}");
        assert!(s.clearance_initial.unwrap() > 0.0, "{name}: starts clear");
        assert!(s.ee_error_max_converged <= 1e-6, "{name}: {s:?}");
    }
}

#[test]
fn inversion_free_runs_and_reports_iterations() {
    for name in SCENARIOS {
        let s = run(name, "inversion_free").summary;
        eprintln!(
            "{name}/inversion_free: iterations max {} mean {:.3}, N_max hits {}, not converged {}, clearance_min {:?}, ee_error_max_converged {:.3e}",
            s.iterations_max,
            s.iterations_mean,
            s.nmax_hits,
            s.not_converged,
            s.clearance_min,
            s.ee_error_max_converged
        );
        assert_eq!(s.samples, run(name, "avoid").summary.samples);
        assert!(s.iterations_max >= 1 && s.iterations_mean.is_finite());
        // Where it converges, it converges to the tolerance.
        assert!(s.ee_error_max_converged <= 1e-6, "{name}: {s:?}");
        assert!(s.clearance_min.unwrap().is_finite());
    }
}

/// 6-D pose on arm7 with the rounded box's chosen-point constraints, and the same check with the moving
/// sphere's Euclidean constraints and the closest-point/chosen-point constraints of the three-obstacle
/// scene (position tasks; the moving obstacle is placed at time `t` through `begin_sample`). Near configurations come from the avoidance run at its smallest clearances
/// (constraints inside their range: J_e differs from the no-avoidance problem's), far ones are seeded
/// random configurations.
#[test]
fn extended_jacobian_with_obstacle_terms_matches_finite_differences() {
    for (name, seed) in [("s3d_samples_multi", 33u64), ("s3d_pose_circle_box", 31), ("s3d_moving_sphere", 32)]
    {
        let file = suite::builtin(name).unwrap();
        let mut with = file.resolve(Some("avoid")).unwrap().build().unwrap();
        let mut without = file.resolve(Some("no_avoid")).unwrap().build().unwrap();
        let out = suite::run(&file.resolve(Some("avoid")).unwrap()).unwrap();
        let traj = &out.trajectory;
        let rotation = with.rotation.unwrap_or_else(|| {
            elude::kinematics::forward::tip_pose(&with.problem.chain, traj.q(0)).unwrap().r
        });
        // The 8 samples of smallest clearance.
        let mut ks: Vec<usize> = (1..traj.samples.len()).collect();
        ks.sort_by(|&a, &b| {
            let ca = traj.samples[a].observation.clearance.unwrap();
            let cb = traj.samples[b].observation.clearance.unwrap();
            ca.total_cmp(&cb)
        });
        let mut rng = common::rng(seed);
        let mut cases: Vec<(usize, Vec<f64>, bool)> =
            ks[..8].iter().map(|&k| (k, traj.q(k).to_vec(), true)).collect();
        for _ in 0..6 {
            cases.push((traj.samples.len() / 2, common::uniform(&mut rng, 7, -1.5, 1.5), false));
        }
        let mut worst: f64 = 0.0;
        let mut active = 0;
        for (k, q, near) in cases {
            let t = k as f64 * traj.dt;
            let q_prev = traj.q(k - 1).to_vec();
            let info = SampleInfo { k, t, q_prev: &q_prev, obstacles: &[] };
            with.problem.objective.begin_sample(&info);
            without.problem.objective.begin_sample(&info);
            let target = Target { position: with.path.position(k, traj.dt), rotation };
            let (je, fd1) = common::je_and_fd(&with.problem, &target, &q_prev, &q, t, 1e-6);
            let (_, fd2) = common::je_and_fd(&with.problem, &target, &q_prev, &q, t, 0.5e-6);
            // Richardson: (4 D(h/2) − D(h)) / 3 cancels the h² term of the central difference, which
            // near a barrier (h → 0, steep 1/h terms) alone reaches ~1e-5 relative at h = 1e-6.
            let fd: Vec<f64> = fd1.iter().zip(&fd2).map(|(a, b)| (4.0 * b - a) / 3.0).collect();
            let e = common::rel_err(&je, &fd);
            worst = worst.max(e);
            let (je0, _) = common::je_and_fd(&without.problem, &target, &q_prev, &q, t, 1e-6);
            let differs = common::rel_err(&je, &je0) > 1e-6;
            if near {
                active += usize::from(differs);
            }
            assert!(e <= 1e-6, "{name}: k = {k}, near = {near}: relative difference {e:.3e}");
        }
        eprintln!(
            "{name}: J_e vs FD worst relative difference {worst:.3e}; obstacle terms active at {active}/8 near configurations"
        );
        assert!(active >= 4, "{name}: obstacle terms should be active near the obstacle ({active}/8)");
    }
}

/// The Panda scenario (`tests/data/panda_pose.toml`) reads `../shared/robots/panda.urdf`, so it is not
/// in the built-in suite and runs only where the shared folder exists.
#[test]
fn panda_pose_with_obstacle() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf = root.join("../shared/robots/panda.urdf");
    if !urdf.is_file() {
        eprintln!("panda_pose: SKIPPED: {} not found (the shared folder is absent)", urdf.display());
        return;
    }
    let file = elude::runs::scenario::ScenarioFile::load(&root.join("tests/data/panda_pose.toml")).unwrap();
    let avoid = suite::run(&file.resolve(Some("avoid")).unwrap()).unwrap().summary;
    eprintln!(
        "panda_pose/avoid: clearance_min {:?}, iterations max {} mean {:.3}, ee_error_max {:.3e} m, orientation {:.3e} rad",
        avoid.clearance_min,
        avoid.iterations_max,
        avoid.iterations_mean,
        avoid.ee_error_max,
        avoid.ee_orientation_error_max
    );
    assert!(avoid.clearance_min.unwrap() > 0.0, "{avoid:?}");
    assert_safe_tracking("panda_pose", &avoid);
    let free = suite::run(&file.resolve(Some("no_avoid")).unwrap()).unwrap().summary;
    eprintln!("panda_pose/no_avoid: clearance_min {:?}", free.clearance_min);
    assert!(free.clearance_min.unwrap() < 0.0, "{free:?}");
}
