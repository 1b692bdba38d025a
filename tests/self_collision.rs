//! Self-collision and collision-body constraints: the chain-rule derivatives (gradient and Hessian
//! of the objective) equal the automatic-differentiation reference at seeded configurations of
//! arm7 with its collision bodies; pair selection honours adjacency and exclusions.

mod common;

use std::sync::Arc;

use elude::avoidance::arm::ArmGeometry;
use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use elude::avoidance::obstacle::motion::{Pose, Static};
use elude::avoidance::obstacle::superquadric::Superquadric;
use elude::avoidance::penalty::Penalty;
use elude::avoidance::self_collision::{PairFilter, SelfCollision};
use elude::inverse::extended::{EvalContext, Extended, Problem};
use elude::inverse::linalg::null_space;
use elude::inverse::objective::{MinDisplacement, Objective};
use elude::inverse::task::{Target, Task};
use elude::scalar::axis_angle;
use nalgebra::DMatrix;

fn arm7_geometry() -> (elude::Chain, ArmGeometry) {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let parts =
        elude::model::bodies::load_bodies(elude::model::robots::ARM7_URDF, "arm7.urdf", &chain, &[], None)
            .unwrap();
    let g = ArmGeometry::collision(&chain, &parts).unwrap();
    (chain, g)
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn check(objective: Objective, chain: elude::Chain, seed: u64, label: &str) {
    let n = chain.dof();
    let problem = Problem { chain, task: Task::Position, objective };
    let mut rng = common::rng(seed);
    let target = Target { position: [0.3, -0.1, 0.5], rotation: axis_angle(&[0.0, 0.0, 1.0], 0.0) };
    let (mut checked, mut active) = (0, 0);
    for _ in 0..200 {
        let q = common::uniform(&mut rng, n, -2.0, 2.0);
        let q_prev = common::uniform(&mut rng, n, -2.0, 2.0);
        let ctx = EvalContext { target: &target, q_prev: &q_prev, t: 0.0 };
        let mut fast = Extended::new(n, 3);
        let mut ad = Extended::new(n, 3);
        fast.first_order_chain(&problem, &ctx, &q);
        ad.first_order_ad(&problem, &ctx, &q);
        let e = max_rel(fast.gradient(), ad.gradient());
        assert!(e <= 1e-11, "{label}: first-order gradient differs by {e:e} at {q:?}");
        let jac = DMatrix::from_column_slice(3, n, ad.task_jacobian());
        let Ok((n0, rank)) = null_space(&jac) else { continue };
        if rank < 3 {
            continue;
        }
        if fast.full_chain(&problem, &ctx, &n0, &q).is_err() || ad.full_ad(&problem, &ctx, &n0, &q).is_err() {
            continue;
        }
        let e = max_rel(fast.gradient(), ad.gradient());
        assert!(e <= 1e-11, "{label}: gradient differs by {e:e} at {q:?}");
        let e = max_rel(fast.hessian(), ad.hessian());
        assert!(e <= 1e-10, "{label}: Hessian differs by {e:e} at {q:?}");
        checked += 1;
        // Configurations where the constraints contribute (the objective beyond min displacement).
        let md: f64 = q.iter().zip(&q_prev).map(|(a, b)| 0.5 * (a - b) * (a - b)).sum();
        active += usize::from((ad.phi - md).abs() > 1e-9);
    }
    assert!(checked >= 150, "{label}: only {checked} regular configurations");
    assert!(active >= 50, "{label}: constraints active at only {active} configurations");
}

#[test]
fn self_collision_chain_rule_matches_ad() {
    let (chain, g) = arm7_geometry();
    let filter = PairFilter::default();
    // A large margin so that many pairs are inside the penalties' range.
    for penalty in [Penalty::External, Penalty::LimitedInternal { h0: -0.2 }] {
        let term = SelfCollision::new(&g, &filter, 0.3, penalty).unwrap();
        assert!(term.len() > 10);
        let objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 7]).unwrap()).unwrap();
        let mut objective = objective;
        objective.push(2.0, Box::new(term)).unwrap();
        check(objective, chain.clone(), 3, &format!("self/{penalty:?}"));
    }
}

#[test]
fn obstacle_constraints_on_collision_capsules_match_ad() {
    let (chain, g) = arm7_geometry();
    let caps: Arc<[_]> = g.capsules().into();
    let all = g.moving_capsules();
    let pose = Pose { rotation: axis_angle(&[0.0, 0.0, 1.0], 0.3), translation: [0.3, 0.1, 0.6] };
    let mut objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 7]).unwrap()).unwrap();
    for (kind, shape) in [
        (ConstraintKind::Euclidean(all.clone()), Superquadric::Sphere { r: 0.2 }),
        (ConstraintKind::ClosestPoint(all.clone()), Superquadric::Ellipsoid { a: 0.3, b: 0.2, c: 0.25 }),
    ] {
        let c = ObstacleConstraint::on_capsules(
            "o",
            kind,
            shape,
            0.3,
            MarginMode::Inflate,
            Penalty::External,
            Arc::new(Static(pose)),
            caps.clone(),
            7,
            None,
        )
        .unwrap();
        objective.push(1.5, Box::new(c)).unwrap();
    }
    check(objective, chain, 5, "obstacle/collision capsules");
}

#[test]
fn pairs_skip_adjacent_and_disabled_links() {
    let (_, g) = arm7_geometry();
    let all = PairFilter::default().body_pairs(&g);
    for &(x, y) in &all {
        let (bx, by) = (&g.bodies()[x], &g.bodies()[y]);
        assert!(bx.part.abs_diff(by.part) >= 2, "{} – {} are adjacent", bx.link, by.link);
    }
    // base, link1..link7, tool (tool and link7 on one part): 9 bodies, 8 parts.
    assert!(all.iter().any(|&(x, y)| g.bodies()[x].link == "base" && g.bodies()[y].link == "tool"));
    let f = PairFilter { disabled: vec![("tool".into(), "base".into())] };
    let some = f.body_pairs(&g);
    assert_eq!(some.len(), all.len() - 1);
    assert!(!some.iter().any(|&(x, y)| g.bodies()[x].link == "base" && g.bodies()[y].link == "tool"));
}

#[test]
fn sampled_pair_contacts_are_seeded_and_find_the_wrist_pair() {
    use elude::avoidance::self_collision::sample_pair_contacts;
    let (chain, g) = arm7_geometry();
    let f = PairFilter::default();
    let a = sample_pair_contacts(&chain, &g, &f, 3000, 9).unwrap();
    assert_eq!(a, sample_pair_contacts(&chain, &g, &f, 3000, 9).unwrap());
    assert_eq!(a.len(), 27);
    let wrist = a.iter().find(|p| p.links == ("link5".to_string(), "link7".to_string())).unwrap();
    // link 6 is 8 cm long: the wrist capsules touch once joint 6 folds far enough, not always.
    assert!(wrist.in_contact > 0 && wrist.in_contact < wrist.samples, "{wrist:?}");
    // Upper arm and forearm links two joints apart on a straight chain never touch.
    let never = a.iter().find(|p| p.links == ("link2".to_string(), "link4".to_string())).unwrap();
    assert_eq!(never.in_contact, 0);
}
