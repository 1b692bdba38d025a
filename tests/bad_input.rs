//! Bad input gets a clear error or a reported status: never a panic, never NaN.

use elude::Chain;
use elude::control::path::Path;
use elude::control::tracker::Tracker;
use elude::inverse::extended::Problem;
use elude::inverse::objective::{MinDisplacement, Objective, SampleInfo};
use elude::inverse::solver::{Settings, Solver, Status};
use elude::inverse::task::{Target, Task};

fn problem() -> Problem {
    Problem {
        chain: Chain::planar(&[0.5; 4], 0.05).unwrap(),
        task: Task::Planar,
        objective: Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 4]).unwrap()).unwrap(),
    }
}

/// The planar 4R has no velocity limits: its tracker runs the paper's unlimited method.
fn tracker(path: Path, q0: &[f64]) -> elude::Result<Tracker> {
    let settings = elude::control::ControllerSettings::new(
        Settings::default(),
        elude::control::LimitSettings::unenforced(),
        1e-3,
    );
    Tracker::with_settings(problem(), settings, path, q0, None)
}

const QA: [f64; 4] = [0.0, -0.2, -0.20731050549194796, 1.8761866106178868];

#[test]
fn nan_or_infinite_target_is_a_status() {
    let mut p = problem();
    let mut solver = Solver::new(&p, Settings::default(), &QA).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut q = QA;
        let sample = SampleInfo { k: 1, t: 0.001, q_prev: &QA, obstacles: &[] };
        let r = solver.solve(&mut p, &Target::at([bad, 0.2, 0.0]), &sample, &mut q);
        assert_eq!(r.status, Status::NonFinite);
        assert_eq!(q, QA, "q must be left untouched");
    }
    // As a path, a NaN sample is rejected when the run is set up.
    let path = Path::Samples { points: vec![[1.0, 0.2, 0.0], [f64::NAN, 0.0, 0.0]] };
    let err = Tracker::new(problem(), Settings::default(), path, 1e-3, &QA, None).unwrap_err();
    assert!(err.to_string().contains("path.points"), "{err}");
}

#[test]
fn unreachable_target_is_a_status_with_finite_q() {
    let path = Path::Fixed { point: [3.0, 1.0, 0.0], duration: 0.05 };
    let traj = tracker(path, &QA).unwrap().run();
    for s in &traj.samples[1..] {
        let r = s.report.unwrap();
        assert_ne!(r.status, Status::Converged);
        assert!(r.residual.is_finite());
    }
    assert!(traj.q.iter().all(|v| v.is_finite()));
}

#[test]
fn stretched_singular_start_is_a_status() {
    let q0 = [0.0; 4];
    let path = Path::Line {
        from: [2.0, 0.0, 0.0],
        to: [1.5, 0.5, 0.0],
        duration: 0.02,
        accel: 0.25,
        decel: 0.25,
        orientation: None,
    };
    let traj = tracker(path, &q0).unwrap().run();
    let r = traj.samples[1].report.unwrap();
    assert_eq!(r.status, Status::Singular);
    assert!(traj.q.iter().all(|v| v.is_finite()));
}

#[test]
fn a_robot_without_velocity_limits_is_refused_when_limits_are_enforced() {
    let path = Path::Fixed { point: [1.0, 0.5, 0.0], duration: 0.01 };
    let e =
        Tracker::new(problem(), Settings::default(), path.clone(), 1e-3, &QA, None).unwrap_err().to_string();
    assert!(e.contains("no velocity limit for joint1") && e.contains("unbounded_velocity"), "{e}");
    let ok = elude::control::LimitSettings { unbounded_velocity: true, ..Default::default() };
    let settings = elude::control::ControllerSettings::new(Settings::default(), ok, 1e-3);
    assert!(Tracker::with_settings(problem(), settings, path, &QA, None).is_ok());
}

#[test]
fn nan_start_and_bad_settings_are_errors() {
    let path = Path::Fixed { point: [1.0, 0.5, 0.0], duration: 0.01 };
    assert!(Tracker::new(problem(), Settings::default(), path.clone(), 1e-3, &[f64::NAN; 4], None).is_err());
    assert!(Tracker::new(problem(), Settings::default(), path.clone(), 1e-3, &[0.0; 3], None).is_err());
    assert!(Tracker::new(problem(), Settings::default(), path.clone(), -1.0, &QA, None).is_err());
    let bad = Settings { eta: 2.5, ..Settings::default() };
    let e = Tracker::new(problem(), bad, path, 1e-3, &QA, None).unwrap_err();
    assert!(e.to_string().contains("eta"), "{e}");
}

#[test]
fn per_joint_terms_of_the_wrong_length_are_refused() {
    use elude::inverse::objective::{JointLimits, Posture};
    let chain = || Chain::planar(&[0.5; 4], 0.05).unwrap();
    let path = || Path::Fixed { point: [1.0, 0.5, 0.0], duration: 0.01 };
    let with = |objective: Objective| Problem { chain: chain(), task: Task::Planar, objective };
    let three = Chain::planar(&[0.5; 3], 0.05).unwrap();
    for (name, objective) in [
        (
            "min_displacement",
            Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 3]).unwrap()).unwrap(),
        ),
        ("posture", Objective::new().with(1.0, Posture::new(vec![1.0; 5], vec![0.0; 5]).unwrap()).unwrap()),
        (
            "joint_limits",
            Objective::new().with(1.0, JointLimits::new(&three, vec![1.0; 3]).unwrap()).unwrap(),
        ),
    ] {
        let got = if name == "posture" { "5" } else { "3" };
        let p = with(objective);
        let e = p.validate().unwrap_err().to_string();
        assert!(
            e.contains(name) && e.contains("expected length 4") && e.contains(&format!("got {got}")),
            "{e}"
        );
        let e = Solver::new(&p, Settings::default(), &QA).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
        let e = Tracker::new(p, Settings::default(), path(), 1e-3, &QA, None).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    // The right lengths pass.
    let ok = Objective::new()
        .with(1.0, MinDisplacement::new(vec![1.0; 4]).unwrap())
        .unwrap()
        .with(1.0, Posture::new(vec![1.0; 4], QA.to_vec()).unwrap())
        .unwrap()
        .with(1.0, JointLimits::new(&chain(), vec![1.0; 4]).unwrap())
        .unwrap();
    assert!(with(ok).validate().is_ok());
}
