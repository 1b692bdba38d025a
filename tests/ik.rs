//! One-shot IK (`elude::inverse::ik`): solutions checked by forward kinematics on seeded random
//! reachable targets (arm7, the Panda and Kinova of `../shared/robots` when present, a planar 4R),
//! within the limits; unreachable targets give `not_found` within the budget, never NaN; bad input is
//! refused; a given seed gives the same answer; the selection and the clearance check do what they
//! say. Attempt budgets only, so that the results do not depend on the machine's load.

use std::path::Path;

use elude::Chain;
use elude::inverse::ik::{Budget, ClearanceCheck, Ik, IkSettings, IkStatus, Selection, mid_range};
use elude::inverse::objective::{Objective, Posture};
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::{Frame, tip_pose};
use elude::model::joint::JointKind;
use elude::scalar::{axis_angle, mat_mul};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn settings(attempts: usize) -> IkSettings {
    IkSettings { budget: Budget::attempts(attempts), ..IkSettings::default() }
}

fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain.ranges().iter().map(|&(lo, hi)| rng.random_range(lo..=hi)).collect()
}

fn target_of(chain: &Chain, q: &[f64]) -> Target {
    let p = tip_pose(chain, q).unwrap();
    Target { position: p.p, rotation: p.r }
}

fn continuous(chain: &Chain, k: usize) -> bool {
    chain.actuated_joint(k).kind == JointKind::Continuous
}

/// Asserts that `q` is within the limits (continuous joints excepted) and reaches `target` to the
/// tolerances, by an independent FK evaluation.
fn assert_solution(chain: &Chain, task: Task, target: &Target, q: &[f64], s: &IkSettings) {
    assert_eq!(q.len(), chain.dof());
    for (k, (&v, &(lo, hi))) in q.iter().zip(chain.ranges().iter()).enumerate() {
        assert!(v.is_finite());
        if !continuous(chain, k) {
            assert!(v >= lo && v <= hi, "joint {k}: {v} outside [{lo}, {hi}]");
        }
    }
    let e = task.error(target, &tip_pose(chain, q).unwrap());
    assert!(e.position <= s.tolerance_position, "position error {:e}", e.position);
    assert!(e.orientation <= s.tolerance_orientation, "orientation error {:e}", e.orientation);
}

/// Solves `count` random reachable targets of `task` from the mid-range seed; all must be solved.
fn solves_random_targets(chain: &Chain, task: Task, count: usize, seed: u64) {
    let s = settings(500);
    let mut ik = Ik::new(chain, task, s).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start = mid_range(chain);
    let mut attempts = 0;
    for i in 0..count {
        let target = target_of(chain, &random_q(chain, &mut rng));
        let r = ik.solve(&target, &start).unwrap();
        assert_eq!(r.status, IkStatus::Solved, "{} target {i}: {r:?}", chain.name());
        assert!(r.position_error <= s.tolerance_position && r.orientation_error <= s.tolerance_orientation);
        assert_solution(chain, task, &target, ik.solution(), &s);
        attempts += r.attempts;
    }
    assert!(attempts >= count);
}

fn shared(file: &str, root: &str, tip: &str) -> Option<Chain> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/robots").join(file);
    if !path.exists() {
        eprintln!("skipped: {} is absent", path.display());
        return None;
    }
    Some(elude::model::urdf::load_file(&path, Some(root), Some(tip), &[]).unwrap())
}

#[test]
fn arm7_pose_and_position_targets_are_solved_within_the_limits() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    solves_random_targets(&chain, Task::Pose, 300, 1);
    solves_random_targets(&chain, Task::Position, 100, 2);
}

#[test]
fn panda_pose_targets_are_solved_within_the_limits() {
    let Some(chain) = shared("panda.urdf", "panda_link0", "panda_hand_tcp") else { return };
    solves_random_targets(&chain, Task::Pose, 300, 3);
}

#[test]
fn planar_4r_targets_are_solved() {
    let chain = elude::model::robots::builtin("planar_4r").unwrap();
    solves_random_targets(&chain, Task::Planar, 200, 4);
}

#[test]
fn continuous_joints_are_unbounded_and_returned_nearest_the_seed() {
    let Some(chain) = shared("kinova_j2s6s200.urdf", "base", "j2s6s200_end_effector") else { return };
    assert!((0..chain.dof()).any(|k| continuous(&chain, k)));
    solves_random_targets(&chain, Task::Pose, 200, 5);
    // A target whose continuous joints sit far outside [−π, π]: solved, each continuous joint within
    // π of the seed's value.
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let s = settings(500);
    let mut ik = Ik::new(&chain, Task::Pose, s).unwrap();
    for _ in 0..20 {
        let mut q = random_q(&chain, &mut rng);
        for k in 0..chain.dof() {
            if continuous(&chain, k) {
                q[k] += 4.0 * std::f64::consts::PI;
            }
        }
        let target = target_of(&chain, &q);
        let seed: Vec<f64> =
            (0..chain.dof()).map(|k| if continuous(&chain, k) { 10.0 } else { q[k] }).collect();
        let r = ik.solve(&target, &seed).unwrap();
        assert!(r.solved());
        assert_solution(&chain, Task::Pose, &target, ik.solution(), &s);
        for k in (0..chain.dof()).filter(|&k| continuous(&chain, k)) {
            assert!((ik.solution()[k] - 10.0).abs() <= std::f64::consts::PI + 1e-12);
        }
    }
}

#[test]
fn a_target_turned_by_pi_from_the_seed_is_solved() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let seed = [0.3, 0.6, -0.2, -1.3, 0.4, 0.9, 0.2];
    let p = tip_pose(&chain, &seed).unwrap();
    for axis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        let target =
            Target { position: p.p, rotation: mat_mul(&p.r, &axis_angle(&axis, std::f64::consts::PI)) };
        let s = settings(500);
        let mut ik = Ik::new(&chain, Task::Pose, s).unwrap();
        let r = ik.solve(&target, &seed).unwrap();
        assert!(r.solved(), "{r:?}");
        assert_solution(&chain, Task::Pose, &target, ik.solution(), &s);
    }
}

#[test]
fn unreachable_targets_are_not_found_within_the_budget_and_never_nan() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let seed = mid_range(&chain);
    for (task, position) in
        [(Task::Pose, [3.0, 0.0, 0.5]), (Task::Position, [0.0, 0.0, -5.0]), (Task::Position, [1e6, 1e6, 1e6])]
    {
        let mut ik = Ik::new(&chain, task, settings(25)).unwrap();
        let r = ik.solve(&Target::at(position), &seed).unwrap();
        assert_eq!(r.status, IkStatus::NotFound);
        assert_eq!(r.attempts, 25);
        assert_eq!(r.solutions, 0);
        assert!(r.position_error.is_finite() && r.position_error > 0.5, "{r:?}");
        assert!(r.orientation_error.is_finite());
        let q = ik.solution();
        for (&v, &(lo, hi)) in q.iter().zip(chain.ranges().iter()) {
            assert!(v.is_finite() && v >= lo && v <= hi);
        }
        // The reported error is the one of the returned configuration.
        let e = task.error(&Target::at(position), &tip_pose(&chain, q).unwrap());
        assert!((e.position - r.position_error).abs() <= 1e-9 * e.position.max(1.0));
    }
    // Planar: beyond the 2 m reach of the 4R.
    let planar = elude::model::robots::builtin("planar_4r").unwrap();
    let mut ik = Ik::new(&planar, Task::Planar, settings(10)).unwrap();
    let r = ik.solve(&Target::at([2.5, 0.0, 0.0]), &[0.1; 4]).unwrap();
    assert_eq!(r.status, IkStatus::NotFound);
    assert!((r.position_error - 0.5).abs() < 1e-3, "{r:?}");
}

#[test]
fn bad_input_is_refused_with_errors() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let seed = mid_range(&chain);
    let good = target_of(&chain, &[0.1; 7]);
    let mut ik = Ik::new(&chain, Task::Pose, settings(5)).unwrap();
    let err = |ik: &mut Ik, t: &Target, q: &[f64]| ik.solve(t, q).unwrap_err().to_string();
    let mut nan = good;
    nan.position[1] = f64::NAN;
    assert!(err(&mut ik, &nan, &seed).contains("target.position[1]"));
    let mut nan = good;
    nan.rotation[2][0] = f64::NAN;
    assert!(err(&mut ik, &nan, &seed).contains("target.rotation"));
    let e = err(&mut ik, &good, &seed[..6]);
    assert!(e.contains("seed") && e.contains('7') && e.contains('6'), "{e}");
    let mut bad_seed = seed.clone();
    bad_seed[3] = f64::INFINITY;
    assert!(err(&mut ik, &good, &bad_seed).contains("q[3]"));
    // Not orthonormal; a reflection.
    let mut skew = good;
    skew.rotation[0][1] += 1e-3;
    let e = err(&mut ik, &skew, &seed);
    assert!(e.contains("target.rotation") && e.contains("orthonormal"), "{e}");
    let mut mirror = good;
    for row in mirror.rotation.iter_mut() {
        row[2] = -row[2];
    }
    assert!(err(&mut ik, &mirror, &seed).contains("determinant"));
    // A position task ignores the rotation.
    let mut ik_pos = Ik::new(&chain, Task::Position, settings(50)).unwrap();
    assert!(ik_pos.solve(&skew, &seed).unwrap().solved());
    // Settings and selections.
    for s in [
        IkSettings { tolerance_position: 0.0, ..settings(1) },
        IkSettings { tolerance_orientation: f64::NAN, ..settings(1) },
        IkSettings { budget: Budget::attempts(0), ..settings(1) },
        IkSettings { stall_ratio: 1.5, ..settings(1) },
        IkSettings { damping: -1.0, ..settings(1) },
    ] {
        assert!(Ik::new(&chain, Task::Pose, s).is_err());
    }
    let e = Ik::new(&chain, Task::Pose, settings(1))
        .unwrap()
        .with_selection(Selection::NearestRest(vec![0.0; 3]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("rest") && e.contains('7') && e.contains('3'), "{e}");
    // No state is left behind by a refused call: the next good one is solved.
    let r = ik.solve(&good, &seed).unwrap();
    assert!(r.solved());
}

#[test]
fn a_given_seed_gives_the_same_answer() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let targets: Vec<Target> = (0..30).map(|_| target_of(&chain, &random_q(&chain, &mut rng))).collect();
    let seed = mid_range(&chain);
    let run = |rng_seed: u64| {
        let mut ik = Ik::new(&chain, Task::Pose, IkSettings { rng_seed, ..settings(100) })
            .unwrap()
            .with_selection(Selection::NearestSeed)
            .unwrap();
        targets
            .iter()
            .map(|t| {
                let r = ik.solve(t, &seed).unwrap();
                (r.attempts, r.iterations, r.solutions, ik.solution().to_vec())
            })
            .collect::<Vec<_>>()
    };
    let a = run(3);
    assert_eq!(a, run(3));
    // Another seed explores other restarts.
    assert_ne!(a, run(4));
    // A solve does not depend on the solves before it.
    let mut ik = Ik::new(&chain, Task::Pose, settings(100)).unwrap();
    let first = ik.solve(&targets[5], &seed).unwrap();
    let q5 = ik.solution().to_vec();
    for t in &targets[..5] {
        ik.solve(t, &seed).unwrap();
    }
    let again = ik.solve(&targets[5], &seed).unwrap();
    assert_eq!((first.attempts, first.iterations), (again.attempts, again.iterations));
    assert_eq!(q5, ik.solution());
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[test]
fn selection_picks_the_best_of_the_solutions_found() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let rest = vec![0.5, -0.4, 0.3, -1.0, 0.2, 0.6, -0.3];
    let s = settings(40);
    let mut first = Ik::new(&chain, Task::Pose, s).unwrap();
    let mut nearest = Ik::new(&chain, Task::Pose, s).unwrap().with_selection(Selection::NearestSeed).unwrap();
    let mut to_rest =
        Ik::new(&chain, Task::Pose, s).unwrap().with_selection(Selection::NearestRest(rest.clone())).unwrap();
    let posture = Objective::new().with(1.0, Posture::new(vec![1.0; 7], rest.clone()).unwrap()).unwrap();
    let mut by_objective =
        Ik::new(&chain, Task::Pose, s).unwrap().with_selection(Selection::Objective(posture)).unwrap();
    let mut strictly_better = 0;
    for _ in 0..15 {
        let target = target_of(&chain, &random_q(&chain, &mut rng));
        let seed = random_q(&chain, &mut rng);
        let f = first.solve(&target, &seed).unwrap();
        let n = nearest.solve(&target, &seed).unwrap();
        let r = to_rest.solve(&target, &seed).unwrap();
        let o = by_objective.solve(&target, &seed).unwrap();
        assert!(f.solved() && n.solved() && r.solved() && o.solved());
        assert_eq!(f.solutions, 1);
        assert_eq!(n.attempts, 40);
        assert!(n.solutions >= 2, "{n:?}");
        for (ik, _) in [(&nearest, n), (&to_rest, r), (&by_objective, o)] {
            assert_solution(&chain, Task::Pose, &target, ik.solution(), &s);
        }
        // The first solution is among the candidates of the others (the same attempts in the
        // same order), so theirs is at least as good.
        let d_first = distance(first.solution(), &seed);
        assert!(distance(nearest.solution(), &seed) <= d_first + 1e-12);
        assert!(distance(to_rest.solution(), &rest) <= distance(first.solution(), &rest) + 1e-12);
        strictly_better += (distance(nearest.solution(), &seed) < d_first - 1e-6) as usize;
        // The posture objective ½|q − rest|² orders the solutions as the distance to the rest does.
        assert_eq!(by_objective.solution(), to_rest.solution());
    }
    assert!(strictly_better > 0);
}

/// Rejects configurations whose first joint is below 0: the clearance is `q[0]` [m, nominal].
#[derive(Debug)]
struct FirstJointPositive;

impl ClearanceCheck for FirstJointPositive {
    fn clearance(&mut self, q: &[f64], frames: &[Frame<f64>]) -> Option<f64> {
        assert_eq!(frames.len(), q.len() + 1);
        Some(q[0])
    }
}

#[test]
fn the_clearance_check_rejects_configurations_below_the_margin() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let s = settings(200);
    let mut ik = Ik::new(&chain, Task::Position, s)
        .unwrap()
        .with_clearance(Box::new(FirstJointPositive), 0.2)
        .unwrap();
    let mut rejected = 0;
    for _ in 0..20 {
        // Reachable with q[0] ≥ 0.2 too: the target of a configuration with q[0] ∈ [0.3, 2].
        let mut q = random_q(&chain, &mut rng);
        q[0] = rng.random_range(0.3..2.0);
        let target = target_of(&chain, &q);
        // Seeded on the mirrored first joint, so that the descent from the seed may land below.
        let mut seed = q.clone();
        seed[0] = -q[0];
        let r = ik.solve(&target, &seed).unwrap();
        assert!(r.solved(), "{r:?}");
        assert!(ik.solution()[0] >= 0.2);
        assert_eq!(r.clearance, Some(ik.solution()[0]));
        assert_solution(&chain, Task::Position, &target, ik.solution(), &s);
        rejected += r.rejected;
    }
    assert!(rejected > 0);
    // A margin nothing meets: every solution is rejected, the status says so.
    let mut ik = Ik::new(&chain, Task::Position, settings(10))
        .unwrap()
        .with_clearance(Box::new(FirstJointPositive), 10.0)
        .unwrap();
    let r = ik.solve(&target_of(&chain, &[0.1; 7]), &[0.1; 7]).unwrap();
    assert_eq!(r.status, IkStatus::NotFound);
    assert_eq!(r.rejected, r.solutions);
    assert!(r.solutions > 0);
}

#[test]
fn the_scene_monitor_keeps_solutions_clear_of_obstacles() {
    let text = include_str!("data/arm7_sphere_loop.toml");
    let mut built = elude::runs::scenario::ScenarioFile::parse(text, "loop", None)
        .unwrap()
        .resolve(None)
        .unwrap()
        .build()
        .unwrap();
    let chain = built.problem.chain.clone();
    // Move the sphere next to the forearm at q0, so that some solutions graze it.
    let frames = elude::kinematics::forward::frames(&chain, &built.q0).unwrap();
    let elbow = frames[3].p;
    let text = text.replace(
        "pose = { xyz = [0.2, -0.6, 1.1] }",
        &format!("pose = {{ xyz = [{}, {}, {}] }}", elbow[0] + 0.12, elbow[1], elbow[2]),
    );
    built = elude::runs::scenario::ScenarioFile::parse(&text, "loop", None)
        .unwrap()
        .resolve(None)
        .unwrap()
        .build()
        .unwrap();
    let monitor = built.scene.monitor(&chain).unwrap().unwrap();
    let mut check = built.scene.monitor(&chain).unwrap().unwrap();
    let margin = 0.05;
    let s = settings(300);
    let mut ik =
        Ik::new(&chain, Task::Position, s).unwrap().with_clearance(Box::new(monitor), margin).unwrap();
    let target = target_of(&chain, &built.q0);
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut rejected = 0;
    for _ in 0..10 {
        let seed = random_q(&chain, &mut rng);
        let r = ik.solve(&target, &seed).unwrap();
        assert!(r.solved(), "{r:?}");
        let q = ik.solution();
        let f = elude::kinematics::forward::frames(&chain, q).unwrap();
        let c = ClearanceCheck::clearance(&mut check, q, &f).unwrap();
        assert!(c >= margin, "clearance {c}");
        assert_eq!(r.clearance, Some(c));
        rejected += r.rejected;
    }
    // The sphere sits where some solutions would put the arm.
    assert!(rejected > 0);
}
