//! J_e from automatic differentiation equals central finite differences of F, for the planar 4R and
//! a 7-joint spatial chain, with the displacement and posture terms active.

mod common;

use elude::Chain;
use elude::inverse::extended::Problem;
use elude::inverse::objective::{JointLimits, MinDisplacement, Objective, Posture};
use elude::inverse::task::{Target, Task};

/// Max relative difference between J_e and central differences of F at `q` (step 1e-6).
fn je_vs_fd(problem: &Problem, target: &Target, q_prev: &[f64], q: &[f64]) -> f64 {
    let (je, fd) = common::je_and_fd(problem, target, q_prev, q, 0.3, 1e-6);
    common::rel_err(&je, &fd)
}

fn objective(chain: &Chain, q_rest: &[f64]) -> Objective {
    let n = chain.dof();
    Objective::new()
        .with(1.0, MinDisplacement::new((1..=n).map(|i| i as f64 * 0.5).collect()).unwrap())
        .unwrap()
        .with(0.7, Posture::new(vec![1.0; n], q_rest.to_vec()).unwrap())
        .unwrap()
        .with(0.3, JointLimits::new(chain, vec![1.0; n]).unwrap())
        .unwrap()
}

#[test]
fn planar_4r_extended_jacobian_matches_finite_differences() {
    let chain = Chain::planar(&[0.7, 0.5, 0.4, 0.3], 0.05).unwrap();
    let mut rng = common::rng(11);
    let mut worst: f64 = 0.0;
    for _ in 0..120 {
        let q = common::uniform(&mut rng, 4, -2.5, 2.5);
        let q_prev = common::uniform(&mut rng, 4, -2.5, 2.5);
        let rest = common::uniform(&mut rng, 4, -1.0, 1.0);
        let problem =
            Problem { objective: objective(&chain, &rest), chain: chain.clone(), task: Task::Planar };
        let target = Target::at([0.3, 0.2, 0.0]);
        worst = worst.max(je_vs_fd(&problem, &target, &q_prev, &q));
    }
    assert!(worst < 1e-6, "worst relative error {worst:e}");
}

#[test]
fn spatial_7_joint_extended_jacobian_matches_finite_differences() {
    let chain = common::spatial7();
    let mut rng = common::rng(12);
    for task in [Task::Position, Task::Pose] {
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            let q = common::uniform(&mut rng, 7, -2.0, 2.0);
            let q_prev = common::uniform(&mut rng, 7, -2.0, 2.0);
            let rest = common::uniform(&mut rng, 7, -1.0, 1.0);
            let problem = Problem { objective: objective(&chain, &rest), chain: chain.clone(), task };
            // A target near the current pose, so the orientation error stays well below π.
            let tip = elude::kinematics::forward::tip_pose(&chain, &q).unwrap();
            let rot = elude::scalar::mat_mul(&tip.r, &elude::scalar::axis_angle(&[0.6, 0.0, 0.8], 0.4));
            let target =
                Target { position: [tip.p[0] + 0.05, tip.p[1] - 0.02, tip.p[2] + 0.01], rotation: rot };
            worst = worst.max(je_vs_fd(&problem, &target, &q_prev, &q));
        }
        assert!(worst < 1e-6, "{task:?}: worst relative error {worst:e}");
    }
}
