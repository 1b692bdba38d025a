//! Every anti-collision constraint term's gradient and Hessian (automatic differentiation through
//! the kinematics) equal central finite differences, for every penalty kind and every Appendix A
//! shape, at seeded configurations near and far from the obstacle.

mod common;

use std::sync::Arc;

use elude::Chain;
use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use elude::avoidance::obstacle::motion::{Pose, Static};
use elude::avoidance::obstacle::superquadric::Superquadric;
use elude::avoidance::penalty::Penalty;
use elude::inverse::extended::{EvalContext, Extended, Problem};
use elude::inverse::objective::Objective;
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::{frames, link_point};
use rand::Rng;

const PENALTIES: [Penalty; 3] = [Penalty::External, Penalty::Internal, Penalty::LimitedInternal { h0: -3.0 }];

/// The distance from the shape's centre to its surface along the local direction `u`.
fn surface_radius(shape: &Superquadric, u: &[f64; 3]) -> f64 {
    let s = |r: f64| shape.value(&[u[0] * r, u[1] * r, u[2] * r]);
    let (mut lo, mut hi) = (0.0, 1e-3);
    while s(hi) < 0.0 {
        hi *= 2.0;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if s(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    lo
}

/// Gradient and Hessian of `objective` at `q`, and their central-difference counterparts.
fn derivatives(chain: &Chain, task: Task, objective: Objective, q: &[f64]) -> (f64, f64) {
    let n = chain.dof();
    let m = task.dim();
    let problem = Problem { chain: chain.clone(), task, objective };
    let mut ext = Extended::new(n, m);
    let target = Target::at([0.0; 3]);
    let ctx = EvalContext { target: &target, q_prev: q, t: 0.0 };
    let n0 = nalgebra::DMatrix::from_fn(n, n - m, |i, j| if i == j + m { 1.0 } else { 0.0 });
    let _ = ext.full(&problem, &ctx, &n0, q);
    let (grad, hess) = (ext.gradient().to_vec(), ext.hessian().to_vec());
    // Fourth-order central differences: (−f(2h) + 8f(h) − 8f(−h) + f(−2h)) / 12h.
    let h = 1e-5;
    let (mut gfd, mut hfd) = (vec![0.0; n], vec![0.0; n * n]);
    for k in 0..n {
        let mut at = |s: f64| {
            let mut qs = q.to_vec();
            qs[k] += s * h;
            ext.first_order(&problem, &ctx, &qs);
            (ext.phi, ext.gradient().to_vec())
        };
        let (f2, g2) = at(2.0);
        let (f1, g1) = at(1.0);
        let (fm1, gm1) = at(-1.0);
        let (fm2, gm2) = at(-2.0);
        gfd[k] = (-f2 + 8.0 * f1 - 8.0 * fm1 + fm2) / (12.0 * h);
        for i in 0..n {
            hfd[i + n * k] = (-g2[i] + 8.0 * g1[i] - 8.0 * gm1[i] + gm2[i]) / (12.0 * h);
        }
    }
    assert!(grad.iter().chain(&hess).all(|v| v.is_finite()));
    (common::rel_err(&grad, &gfd), common::rel_err(&hess, &hfd))
}

/// Places `shape` so that the point at (link, λ) of `q` lies at `factor` times the surface radius
/// from its centre along a random direction (factor < 1: inside), with a random orientation.
fn placed(
    rng: &mut rand_chacha::ChaCha8Rng,
    chain: &Chain,
    q: &[f64],
    shape: &Superquadric,
    factor: f64,
) -> (Pose, (usize, f64)) {
    let f = frames(chain, q).unwrap();
    let k = rng.random_range(0..chain.dof());
    let lambda = rng.random_range(0.1..0.9);
    let x = link_point(&f, k, lambda);
    let planar = shape.is_planar();
    let angles = common::uniform(rng, 3, -3.0, 3.0);
    let rpy = if planar { [0.0, 0.0, angles[2]] } else { [angles[0], angles[1], angles[2]] };
    let rotation = elude::scalar::rpy_matrix(rpy);
    let th = rng.random_range(0.0..std::f64::consts::TAU);
    let ph: f64 = if planar { 0.0 } else { rng.random_range(-1.2..1.2) };
    let u_local = [th.cos() * ph.cos(), th.sin() * ph.cos(), ph.sin()];
    let r = surface_radius(shape, &u_local) * factor;
    // centre = x − R u_local r, so that x_local = u_local r.
    let u = elude::scalar::mat_vec(&rotation, &u_local);
    (Pose { rotation, translation: [x[0] - u[0] * r, x[1] - u[1] * r, x[2] - u[2] * r] }, (k, lambda))
}

fn check_shape(chain: &Chain, task: Task, shape: Superquadric, kinds: &[ConstraintKind], seed: u64) {
    let mut rng = common::rng(seed);
    let n = chain.dof();
    let radii = vec![0.05; n];
    let (mut tested, mut skipped) = (0, 0);
    for penalty in PENALTIES {
        for kind in kinds {
            // External penalties act inside (violated constraints), barriers outside.
            let factors = match penalty {
                Penalty::External => [(true, 0.8), (true, 0.95), (false, 30.0)],
                _ => [(true, 1.3), (true, 1.6), (false, 30.0)],
            };
            for (near, factor) in factors {
                for _ in 0..8 {
                    let q = common::uniform(&mut rng, n, -2.0, 2.0);
                    let (pose, point) = placed(&mut rng, chain, &q, &shape, factor);
                    // Chosen points: the placed one and the tip (a point that never moves, such as the
                    // base, would add a constant that finite differences cannot resolve next to).
                    let kind = match kind {
                        ConstraintKind::Points(_) => ConstraintKind::Points(vec![point, (n - 1, 1.0)]),
                        other => other.clone(),
                    };
                    let term = ObstacleConstraint::new(
                        "c",
                        kind.clone(),
                        shape,
                        0.02,
                        MarginMode::Inflate,
                        penalty,
                        Arc::new(Static(pose)),
                        &radii,
                        None,
                    )
                    .unwrap();
                    // Barriers: skip configurations where another point penetrates the obstacle (its
                    // finite continuation is huge there, and finite differences of the value cannot
                    // resolve the gradient next to it).
                    // Also skip configurations within 1e-3 of a penalty's kink (h₀ for the limited
                    // internal penalty, 0 for the external one: C¹ there, so the Hessian jumps).
                    let f = frames(chain, &q).unwrap();
                    let ctx = elude::inverse::objective::TermContext {
                        q: &q,
                        frames: &f,
                        q_prev: &q,
                        t: 0.0,
                        chain,
                    };
                    let mut near_kink = false;
                    term.for_each_h(&ctx, |_, h| {
                        near_kink |= match penalty {
                            Penalty::External => h.abs() < 1e-3,
                            Penalty::LimitedInternal { h0 } => (h - h0).abs() < 1e-3,
                            Penalty::Internal => false,
                        }
                    });
                    let violated = elude::inverse::objective::Term::check(&term, &ctx).violated > 0;
                    if near_kink || (penalty != Penalty::External && violated) {
                        skipped += 1;
                        continue;
                    }
                    let (eg, eh) = derivatives(chain, task, Objective::new().with(0.01, term).unwrap(), &q);
                    assert!(
                        eg < 1e-6 && eh < 1e-6,
                        "{} {kind:?} {penalty:?} near={near} f={factor}: gradient {eg:e}, hessian {eh:e}",
                        shape.kind()
                    );
                    tested += 1;
                }
            }
        }
    }
    assert!(tested >= 3 * skipped, "{} tested {tested}, skipped {skipped}", shape.kind());
}

/// Chosen points (replaced per sample by the placed point and the tip).
fn all_points(_n: usize) -> ConstraintKind {
    ConstraintKind::Points(vec![])
}

#[test]
fn planar_shapes_on_the_4r() {
    let chain = Chain::planar(&[0.7, 0.5, 0.4, 0.3], 0.05).unwrap();
    let links = ConstraintKind::ClosestPoint(vec![0, 1, 2, 3]);
    let euclid = ConstraintKind::Euclidean(vec![0, 1, 2, 3]);
    let shapes = [
        (Superquadric::Circle { r: 0.3 }, vec![all_points(4), links.clone(), euclid]),
        (Superquadric::Ellipse { a: 0.4, b: 0.2 }, vec![all_points(4), links]),
        (Superquadric::SuperEllipse { a: 0.46, b: 0.2, n: 4 }, vec![all_points(4)]),
        (Superquadric::Trapezoid2d { a: 0.3, m: 0.2, d: 0.25, n: 2 }, vec![all_points(4)]),
    ];
    for (i, (shape, kinds)) in shapes.into_iter().enumerate() {
        check_shape(&chain, Task::Planar, shape, &kinds, 40 + i as u64);
    }
}

#[test]
fn spatial_shapes_on_a_7_joint_chain() {
    let chain = common::spatial7();
    let links = ConstraintKind::ClosestPoint((0..7).collect());
    let shapes = [
        (
            Superquadric::Sphere { r: 0.15 },
            vec![all_points(7), links.clone(), ConstraintKind::Euclidean((0..7).collect())],
        ),
        (Superquadric::Ellipsoid { a: 0.2, b: 0.1, c: 0.15 }, vec![all_points(7), links]),
        (Superquadric::Even { a: 0.2, b: 0.1, c: 0.15, n: 2 }, vec![all_points(7)]),
        (Superquadric::Cylindrical { r: 0.1, h: 0.2, n: 3 }, vec![all_points(7)]),
        (Superquadric::General { a: 0.2, b: 0.15, c: 0.1, l: 1, m: 2, n: 3 }, vec![all_points(7)]),
        (Superquadric::Trapezoid { a: 0.3, m: 0.2, d: 0.25, c: 0.2, n: 1 }, vec![all_points(7)]),
        (Superquadric::Pyramid { m1: -0.2, d1: 0.3, m2: -0.2, d2: 0.25, c: 0.3, n: 1 }, vec![all_points(7)]),
        (Superquadric::Cone { m: -0.3, d: 0.3, c: 0.4, n: 1 }, vec![all_points(7)]),
    ];
    for (i, (shape, kinds)) in shapes.into_iter().enumerate() {
        shape.validate().unwrap();
        check_shape(&chain, Task::Position, shape, &kinds, 50 + i as u64);
    }
}
