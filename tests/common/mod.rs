//! Helpers shared by the behaviour tests.
#![allow(dead_code)]

pub mod rate_check;

use std::f64::consts::FRAC_PI_2;

use elude::Chain;
use elude::inverse::extended::{EvalContext, Extended, Problem, offset_task_vector};
use elude::inverse::linalg::null_space;
use elude::inverse::task::Target;
use elude::model::joint::{Joint, JointKind, Limits, Link, Origin};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A uniformly random vector in [lo, hi]^n.
pub fn uniform(rng: &mut ChaCha8Rng, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(lo..hi)).collect()
}

/// A 7-joint spatial chain built in code with non-trivial origins (rpy) and axes, a fixed joint in
/// the middle, and a tool offset: a generic test chain, not a real robot.
pub fn spatial7() -> Chain {
    let origins = [
        ([0.0, 0.0, 0.333], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 0.0], [-FRAC_PI_2, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, -0.316, 0.0], [FRAC_PI_2, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0825, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([-0.0825, 0.384, 0.0], [-FRAC_PI_2, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.088, 0.0, 0.0], [FRAC_PI_2, 0.1, 0.2], [0.3, 0.0, 1.0]),
    ];
    let mut links = vec![Link::named("l0")];
    let mut joints = vec![];
    for (i, (xyz, rpy, axis)) in origins.iter().enumerate() {
        if i == 4 {
            // a fixed joint in the middle of the chain
            joints.push(Joint {
                name: "fixed_mid".into(),
                kind: JointKind::Fixed,
                parent: links.last().unwrap().name.clone(),
                child: "mid".into(),
                origin: Origin { xyz: [0.01, 0.02, 0.03], rpy: [0.1, -0.2, 0.3] },
                axis: [1.0, 0.0, 0.0],
                limits: None,
            });
            links.push(Link::named("mid"));
        }
        let child = format!("l{}", i + 1);
        joints.push(Joint {
            name: format!("j{}", i + 1),
            kind: JointKind::Revolute,
            parent: links.last().unwrap().name.clone(),
            child: child.clone(),
            origin: Origin { xyz: *xyz, rpy: *rpy },
            axis: *axis,
            limits: Some(Limits { lower: -2.9, upper: 2.9, velocity: 2.0, effort: 80.0 }),
        });
        links.push(Link { name: child, inertial: None, collision_radius: Some(0.06) });
    }
    joints.push(Joint {
        name: "tool".into(),
        kind: JointKind::Fixed,
        parent: "l7".into(),
        child: "tool".into(),
        origin: Origin { xyz: [0.0, 0.0, 0.107], rpy: [0.0, 0.0, -0.785] },
        axis: [1.0, 0.0, 0.0],
        limits: None,
    });
    links.push(Link::named("tool"));
    Chain::new("spatial7", joints, links, vec![]).unwrap()
}

/// The largest absolute entry of `a − b` divided by `max(1, max |b|)`.
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

/// J_e at `q` and its central-difference counterpart with step `h`: (J_e, FD).
pub fn je_and_fd(
    problem: &Problem,
    target: &Target,
    q_prev: &[f64],
    q: &[f64],
    t: f64,
    h: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = problem.dof();
    let m = problem.task.dim();
    let mut ext = Extended::new(n, m);
    let ctx = EvalContext { target, q_prev, t };
    ext.first_order(problem, &ctx, q);
    let jac = DMatrix::from_column_slice(m, n, ext.task_jacobian());
    let (n0, rank) = null_space(&jac).unwrap();
    assert_eq!(rank, m);
    ext.full(problem, &ctx, &n0, q).unwrap();
    let je = ext.je.clone();
    let mut fd = DMatrix::zeros(n, n);
    for k in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[k] += h;
        qm[k] -= h;
        let fp = offset_task_vector(&mut ext, problem, &ctx, &n0, &qp).unwrap();
        let fm = offset_task_vector(&mut ext, problem, &ctx, &n0, &qm).unwrap();
        for i in 0..n {
            fd[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    (je.as_slice().to_vec(), fd.as_slice().to_vec())
}
