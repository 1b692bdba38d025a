//! Every built-in objective term's gradient and Hessian (automatic differentiation through the
//! kinematics) equal central finite differences at seeded configurations.

mod common;

use elude::Chain;
use elude::inverse::extended::{EvalContext, Extended, Problem};
use elude::inverse::objective::{JointLimits, MinDisplacement, Objective, Posture, Term};
use elude::inverse::task::{Target, Task};

/// Checks ∇φ and ∇²φ of `objective` on `chain` against central differences of φ and ∇φ.
fn check(chain: &Chain, objective: Objective, seed: u64, samples: usize) {
    let n = chain.dof();
    let problem = Problem { chain: chain.clone(), task: Task::Planar, objective };
    let mut ext = Extended::new(n, 2);
    let target = Target::at([0.1, 0.2, 0.0]);
    let mut rng = common::rng(seed);
    let n0 = nalgebra::DMatrix::from_fn(n, n - 2, |i, j| if i == j + 2 { 1.0 } else { 0.0 });
    for _ in 0..samples {
        let q = common::uniform(&mut rng, n, -2.5, 2.5);
        let q_prev = common::uniform(&mut rng, n, -2.5, 2.5);
        let ctx = EvalContext { target: &target, q_prev: &q_prev, t: 0.0 };
        let _ = ext.full(&problem, &ctx, &n0, &q);
        let grad = ext.gradient().to_vec();
        let hess = ext.hessian().to_vec();
        let h = 1e-5;
        let (mut gfd, mut hfd) = (vec![0.0; n], vec![0.0; n * n]);
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            ext.first_order(&problem, &ctx, &qp);
            let (fp, gp) = (ext.phi, ext.gradient().to_vec());
            ext.first_order(&problem, &ctx, &qm);
            let (fm, gm) = (ext.phi, ext.gradient().to_vec());
            gfd[k] = (fp - fm) / (2.0 * h);
            for i in 0..n {
                hfd[i + n * k] = (gp[i] - gm[i]) / (2.0 * h);
            }
        }
        let eg = common::rel_err(&grad, &gfd);
        let eh = common::rel_err(&hess, &hfd);
        assert!(eg < 1e-6 && eh < 1e-6, "gradient {eg:e}, hessian {eh:e} at {q:?}");
    }
}

#[test]
fn min_displacement_derivatives() {
    let chain = Chain::planar(&[0.7, 0.5, 0.4, 0.3], 0.05).unwrap();
    let term = MinDisplacement::new(vec![1.0, 2.0, 0.5, 3.0]).unwrap();
    check(&chain, Objective::new().with(1.3, term).unwrap(), 31, 100);
}

#[test]
fn posture_derivatives() {
    let chain = common::spatial7();
    let term = Posture::new(vec![1.0, 2.0, 0.5, 3.0, 1.0, 1.0, 0.1], vec![0.1; 7]).unwrap();
    check(&chain, Objective::new().with(0.4, term).unwrap(), 32, 100);
}

#[test]
fn joint_limit_derivatives() {
    let chain = common::spatial7();
    let term = JointLimits::new(&chain, vec![1.0; 7]).unwrap();
    check(&chain, Objective::new().with(2.0, term).unwrap(), 33, 100);
}

/// A user term written once over the scalar: the squared height of the tip plus a time-dependent
/// pull of joint 1, to check that terms see the frames and the time.
#[derive(Debug)]
struct TipHeight;

impl Term for TipHeight {
    fn name(&self) -> &str {
        "tip_height"
    }
    fn value<T: elude::scalar::Scalar>(&self, ctx: &elude::inverse::objective::TermContext<'_, T>) -> T {
        let tip = &ctx.frames[ctx.frames.len() - 1];
        tip.p[2] * tip.p[2] + (ctx.q[0] - T::from(ctx.t)).sin()
    }
}

#[test]
fn user_term_derivatives_through_the_frames() {
    check(&common::spatial7(), Objective::new().with(1.0, TipHeight).unwrap(), 34, 100);
}

#[test]
fn invalid_weights_are_errors() {
    assert!(MinDisplacement::new(vec![1.0, f64::NAN]).is_err());
    assert!(Posture::new(vec![1.0; 3], vec![0.0; 2]).is_err());
    assert!(Objective::new().with(f64::INFINITY, TipHeight).is_err());
}
