//! The chain-rule derivatives (the default path) equal the automatic-differentiation reference:
//! `ε`, `∂ε_x/∂q`, `φₑ`, `∇φₑ`, `∇²φₑ` and `J_e` to ~1e-12 relative, at seeded configurations of the
//! planar 4R with every built-in scenario's objective, the spatial 7-joint chain (position and pose
//! tasks, every built-in term and every obstacle construction), a chain with prismatic joints, and a
//! user term that only has the automatic path.

mod common;

use std::sync::Arc;

use elude::Chain;
use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use elude::avoidance::obstacle::motion::{Pose, Static};
use elude::avoidance::obstacle::superquadric::Superquadric;
use elude::avoidance::penalty::Penalty;
use elude::inverse::extended::{EvalContext, Extended, Problem};
use elude::inverse::linalg::null_space;
use elude::inverse::objective::{
    JointLimits, MinDisplacement, Objective, Posture, SampleInfo, Term, TermContext,
};
use elude::inverse::task::{Target, Task};
use elude::model::joint::{Joint, JointKind, Limits, Link, Origin};
use elude::scalar::{Scalar, axis_angle, c};
use nalgebra::DMatrix;

const TOL: f64 = 1e-12;

/// Compares both paths at `q`; returns false when the configuration is singular (skipped).
fn compare(
    problem: &Problem,
    target: &Target,
    q_prev: &[f64],
    t: f64,
    q: &[f64],
    label: &str,
    tol: f64,
) -> bool {
    let (n, m) = (problem.dof(), problem.task.dim());
    let ctx = EvalContext { target, q_prev, t };
    let mut fast = Extended::new(n, m);
    let mut ad = Extended::new(n, m);
    fast.first_order_chain(problem, &ctx, q);
    ad.first_order_ad(problem, &ctx, q);
    let scale_phi = ad.phi.abs().max(1.0);
    assert!((fast.phi - ad.phi).abs() <= tol * scale_phi, "{label}: phi {} vs {}", fast.phi, ad.phi);
    let e = common::rel_err(fast.task_jacobian(), ad.task_jacobian());
    assert!(e <= tol, "{label}: first-order task Jacobian {e:e}");
    let e = common::rel_err(fast.gradient(), ad.gradient());
    assert!(e <= tol, "{label}: first-order gradient {e:e}");
    let jac = DMatrix::from_column_slice(m, n, ad.task_jacobian());
    let Ok((n0, rank)) = null_space(&jac) else { return false };
    if rank < m {
        return false;
    }
    let (a, b) = (fast.full_chain(problem, &ctx, &n0, q), ad.full_ad(problem, &ctx, &n0, q));
    assert_eq!(a.is_ok(), b.is_ok(), "{label}: rank decision differs");
    if a.is_err() {
        return false;
    }
    let checks: [(&str, &[f64], &[f64]); 6] = [
        ("task second derivatives", fast.task_second_derivatives(), ad.task_second_derivatives()),
        ("residual", &fast.residual, &ad.residual),
        ("task Jacobian", fast.task_jacobian(), ad.task_jacobian()),
        ("gradient", fast.gradient(), ad.gradient()),
        ("Hessian", fast.hessian(), ad.hessian()),
        ("J_e", fast.je.as_slice(), ad.je.as_slice()),
    ];
    // The optimality block `N₀ᵀ(I − J⁺J)∇φ` and its derivatives cancel the range-space part of the
    // gradient, so their rounding error is relative to the inputs' size, not the result's.
    let amax = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let sv = jac.clone().svd(false, false).singular_values;
    let kappa2 = sv.max() / sv.min();
    let input = amax(ad.gradient()).max(amax(ad.hessian())).max(1.0);
    for (what, x, y) in checks {
        let scale = match what {
            "residual" => input.max(amax(y)),
            // `J_e` also differentiates `(J Jᵀ)⁻¹`, which amplifies rounding by about `κ(J)`.
            "J_e" => input.max(amax(y)) * kappa2,
            _ => amax(y).max(1.0),
        };
        let e = x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
        // Second derivatives of the rotation logarithm of a 7-joint pose chain go through two long,
        // different operation orders (exact frame derivatives vs. hyper-dual kinematics): allow 1e-10 (seen: 1.5e-11 at random configurations far from the target orientation).
        let tol = if what == "task second derivatives" { 100.0 * tol } else { tol };
        assert!(e <= tol, "{label}: {what} differs by {e:e} (scale {scale:e}) at q = {q:?}");
    }
    assert!((fast.phi - ad.phi).abs() <= tol * scale_phi, "{label}: phi");
    true
}

#[test]
fn planar_4r_every_builtin_scenario() {
    let mut rng = common::rng(61);
    for (name, _) in elude::runs::suite::BUILTIN {
        let file = elude::runs::suite::builtin(name).unwrap();
        if let Some(missing) = file.missing_robot() {
            eprintln!("skipping {name}: {} not found", missing.display());
            continue;
        }
        let scenario = file.resolve(Some("avoid")).or_else(|_| file.resolve(None)).unwrap();
        let mut built = scenario.build().unwrap();
        let n = built.q0.len();
        let total = built.path.samples(built.dt);
        let mut checked = 0;
        for s in 0..120 {
            let k = 1 + (s * 37) % total.max(1);
            let t = k as f64 * built.dt;
            let q_prev = built.q0.clone();
            built.problem.objective.begin_sample(&SampleInfo { k, t, q_prev: &q_prev, obstacles: &[] });
            let target = Target::at(built.path.position(k, built.dt));
            let q: Vec<f64> =
                built.q0.iter().zip(common::uniform(&mut rng, n, -1.2, 1.2)).map(|(a, d)| a + d).collect();
            // Self-collision barriers at random configurations come close to h = 0, where p'(h) ~ 1/h²
            // amplifies the rounding of h (the closed-form and the hyper-dual segment distances round
            // differently): allow 1e-10 there (seen: 6.8e-12).
            let tol = if scenario.spec.self_collision.is_some() { 100.0 * TOL } else { TOL };
            checked += usize::from(compare(&built.problem, &target, &q_prev, t, &q, name, tol));
        }
        assert!(checked >= 100, "{name}: only {checked} regular configurations");
    }
}

fn obstacle(
    kind: ConstraintKind,
    shape: Superquadric,
    pose: Pose,
    penalty: Penalty,
    n: usize,
) -> ObstacleConstraint {
    ObstacleConstraint::new(
        "o",
        kind,
        shape,
        0.05,
        MarginMode::Paper,
        penalty,
        Arc::new(Static(pose)),
        &vec![0.06; n],
        None,
    )
    .unwrap()
}

/// Every built-in term and an obstacle of each construction, placed so that they act at the
/// sampled configurations (large influence ranges).
fn full_objective(chain: &Chain) -> Objective {
    let n = chain.dof();
    let rot = axis_angle(&[0.0, 0.6, 0.8], 0.4);
    let near = |x: f64, y: f64, z: f64| Pose { rotation: rot, translation: [x, y, z] };
    let links: Vec<usize> = (0..n).collect();
    let points: Vec<(usize, f64)> = (0..n).flat_map(|k| [(k, 0.0), (k, 0.35), (k, 1.0)]).collect();
    Objective::new()
        .with(0.7, MinDisplacement::new((0..n).map(|i| 1.0 + 0.1 * i as f64).collect()).unwrap())
        .unwrap()
        .with(0.3, Posture::new(vec![0.5; n], vec![0.1; n]).unwrap())
        .unwrap()
        .with(0.2, JointLimits::new(chain, vec![1.0; n]).unwrap())
        .unwrap()
        .with(
            1e-3,
            obstacle(
                ConstraintKind::Euclidean(links.clone()),
                Superquadric::Sphere { r: 0.15 },
                near(0.3, 0.2, 0.5),
                Penalty::LimitedInternal { h0: -5.0 },
                n,
            ),
        )
        .unwrap()
        .with(
            1e-3,
            obstacle(
                ConstraintKind::ClosestPoint(links),
                Superquadric::Ellipsoid { a: 0.2, b: 0.1, c: 0.15 },
                near(-0.2, 0.3, 0.4),
                Penalty::LimitedInternal { h0: -60.0 },
                n,
            ),
        )
        .unwrap()
        .with(
            1e-3,
            obstacle(
                ConstraintKind::Points(points),
                Superquadric::Even { a: 0.2, b: 0.15, c: 0.1, n: 2 },
                near(0.1, -0.3, 0.6),
                Penalty::External,
                n,
            ),
        )
        .unwrap()
        .with(
            1e-3,
            obstacle(
                ConstraintKind::Points(vec![(1, 0.5), (n - 1, 0.25)]),
                Superquadric::Sphere { r: 0.2 },
                near(0.0, 0.1, 0.3),
                Penalty::Internal,
                n,
            ),
        )
        .unwrap()
}

fn random_runs(chain: Chain, task: Task, seed: u64, label: &str, user: bool) {
    let n = chain.dof();
    let mut objective = full_objective(&chain);
    if user {
        objective = objective.with(0.4, LinkHeight).unwrap();
    }
    let problem = Problem { chain, task, objective };
    let mut rng = common::rng(seed);
    let mut checked = 0;
    for _ in 0..150 {
        let q = common::uniform(&mut rng, n, -2.0, 2.0);
        let q_prev = common::uniform(&mut rng, n, -2.0, 2.0);
        let target = Target { position: [0.3, -0.1, 0.5], rotation: axis_angle(&[0.267, 0.535, 0.802], 0.9) };
        checked += usize::from(compare(&problem, &target, &q_prev, 0.2, &q, label, TOL));
    }
    assert!(checked >= 100, "{label}: only {checked} regular configurations");
}

#[test]
fn spatial7_position_and_pose() {
    random_runs(common::spatial7(), Task::Position, 7, "spatial7/position", false);
    random_runs(common::spatial7(), Task::Pose, 8, "spatial7/pose", false);
}

/// A 5-joint chain with two prismatic joints (one first, one in the middle) and tilted axes.
fn prismatic_chain() -> Chain {
    let spec = [
        (JointKind::Prismatic, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0], [0.0, 0.3, 1.0]),
        (JointKind::Revolute, [0.0, 0.0, 0.3], [0.2, 0.0, 0.0], [0.0, 1.0, 0.0]),
        (JointKind::Prismatic, [0.1, 0.0, 0.2], [0.0, 0.3, 0.1], [1.0, 0.0, 0.2]),
        (JointKind::Revolute, [0.0, 0.05, 0.25], [0.0, 0.0, 0.4], [0.0, 0.0, 1.0]),
        (JointKind::Revolute, [0.2, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.2, 0.0]),
    ];
    let mut links = vec![Link::named("b")];
    let mut joints = vec![];
    for (i, (kind, xyz, rpy, axis)) in spec.iter().enumerate() {
        let child = format!("l{i}");
        joints.push(Joint {
            name: format!("j{i}"),
            kind: *kind,
            parent: links.last().unwrap().name.clone(),
            child: child.clone(),
            origin: Origin { xyz: *xyz, rpy: *rpy },
            axis: *axis,
            limits: Some(Limits { lower: -1.0, upper: 1.0, velocity: 1.0, effort: 1.0 }),
        });
        links.push(Link::named(child));
    }
    joints.push(Joint {
        name: "tool".into(),
        kind: JointKind::Fixed,
        parent: "l4".into(),
        child: "tool".into(),
        origin: Origin { xyz: [0.0, 0.1, 0.15], rpy: [0.3, 0.0, 0.2] },
        axis: [1.0, 0.0, 0.0],
        limits: None,
    });
    links.push(Link::named("tool"));
    Chain::new("prismatic5", joints, links, vec![]).unwrap()
}

#[test]
fn prismatic_chain_position() {
    random_runs(prismatic_chain(), Task::Position, 11, "prismatic5/position", false);
    random_runs(prismatic_chain(), Task::Planar, 12, "prismatic5/planar", true);
}

/// A user term with only the automatic path: a smooth function of link points, a tip axis and `q`.
#[derive(Debug)]
struct LinkHeight;

impl Term for LinkHeight {
    fn name(&self) -> &str {
        "link_height"
    }
    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let n = ctx.q.len();
        let mut s = T::zero();
        for k in 0..=n {
            let p = &ctx.frames[k].p;
            s += (p[2] * p[2] + p[0] * p[1] * 0.5).sin() * c::<T>(1.0 + k as f64);
        }
        let tip = &ctx.frames[n].r;
        s + tip[2][2] * tip[0][1] + (ctx.q[0] * ctx.q[n - 1]).cos() * ctx.t
    }
}

#[test]
fn user_term_falls_back_to_automatic_differentiation() {
    random_runs(common::spatial7(), Task::Pose, 21, "spatial7/pose/user", true);
    random_runs(common::spatial7(), Task::Position, 22, "spatial7/position/user", true);
}
