//! The term given by plain `f64` functions ([`FunctionTerm`]): its finite-difference gradient and
//! Hessian against the closed forms at seeded configurations, the solver's fast path against its
//! automatic-differentiation reference, and a controller run with it against the same run with the
//! built-in term it reproduces.

mod common;

use elude::inverse::extended::{EvalContext, Extended, Problem};
use elude::inverse::objective::{FunctionTerm, MinDisplacement, Objective, Posture};
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::tip_pose;
use elude::{Controller, ControllerSettings, LimitSettings, Settings};

/// `φ(q) = Σ sin(qᵢ) q²ᵢ₊₁ + exp(0.1 Σ qᵢ)`, with its gradient and Hessian in closed form.
fn phi(q: &[f64]) -> f64 {
    let n = q.len();
    (0..n - 1).map(|i| q[i].sin() * q[i + 1] * q[i + 1]).sum::<f64>() + (0.1 * q.iter().sum::<f64>()).exp()
}

fn grad(q: &[f64], out: &mut [f64]) {
    let n = q.len();
    let e = 0.1 * (0.1 * q.iter().sum::<f64>()).exp();
    out.fill(e);
    for i in 0..n - 1 {
        out[i] += q[i].cos() * q[i + 1] * q[i + 1];
        out[i + 1] += 2.0 * q[i].sin() * q[i + 1];
    }
}

fn hess(q: &[f64], out: &mut [f64]) {
    let n = q.len();
    let e = 0.01 * (0.1 * q.iter().sum::<f64>()).exp();
    out.fill(e);
    for i in 0..n - 1 {
        out[i * n + i] -= q[i].sin() * q[i + 1] * q[i + 1];
        out[(i + 1) * n + i + 1] += 2.0 * q[i].sin();
        let c = 2.0 * q[i].cos() * q[i + 1];
        out[i * n + i + 1] += c;
        out[(i + 1) * n + i] += c;
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn finite_differences_match_the_closed_forms() {
    let n = 7;
    let value_only = FunctionTerm::new("phi", n, Box::new(phi), None, None).unwrap();
    let with_gradient = FunctionTerm::new("phi", n, Box::new(phi), Some(Box::new(grad)), None).unwrap();
    let mut rng = common::rng(41);
    let (mut worst_g, mut worst_h_values, mut worst_h_grad) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..100 {
        let q = common::uniform(&mut rng, n, -2.5, 2.5);
        let (mut g, mut h) = (vec![0.0; n], vec![0.0; n * n]);
        grad(&q, &mut g);
        hess(&q, &mut h);
        worst_g = worst_g.max(max_abs_diff(&value_only.gradient(&q), &g));
        worst_h_values = worst_h_values.max(max_abs_diff(&value_only.hessian(&q), &h));
        worst_h_grad = worst_h_grad.max(max_abs_diff(&with_gradient.hessian(&q), &h));
        assert_eq!(with_gradient.gradient(&q), g, "a given gradient is used as it is");
    }
    // The function and its derivatives are of order 1–10 on this box.
    assert!(worst_g < 1e-8, "gradient by central differences: {worst_g:e}");
    assert!(worst_h_values < 1e-5, "Hessian by second differences of values: {worst_h_values:e}");
    assert!(worst_h_grad < 1e-8, "Hessian by differences of the gradient: {worst_h_grad:e}");
}

/// The fast path (given or finite-difference derivatives) and the automatic-differentiation reference
/// (the Taylor expansion on dual numbers) give the same `∇φₑ` and `∇²φₑ` inside the extended model.
#[test]
fn fast_path_agrees_with_the_automatic_reference() {
    let chain = common::spatial7();
    let n = chain.dof();
    let target = Target::at([0.3, 0.2, 0.5]);
    let n0 = nalgebra::DMatrix::from_fn(n, n - 3, |i, j| if i == j + 3 { 1.0 } else { 0.0 });
    let mut rng = common::rng(42);
    for given in [0, 1, 2] {
        let term = match given {
            0 => FunctionTerm::new("phi", n, Box::new(phi), None, None),
            1 => FunctionTerm::new("phi", n, Box::new(phi), Some(Box::new(grad)), None),
            _ => FunctionTerm::new("phi", n, Box::new(phi), Some(Box::new(grad)), Some(Box::new(hess))),
        }
        .unwrap();
        let problem = Problem {
            chain: chain.clone(),
            task: Task::Position,
            objective: Objective::new().with(0.7, term).unwrap(),
        };
        let mut ext = Extended::new(n, 3);
        for _ in 0..20 {
            let q = common::uniform(&mut rng, n, -2.0, 2.0);
            let ctx = EvalContext { target: &target, q_prev: &q, t: 0.0 };
            let _ = ext.full_chain(&problem, &ctx, &n0, &q);
            let (g1, h1, phi1) = (ext.gradient().to_vec(), ext.hessian().to_vec(), ext.phi);
            let _ = ext.full_ad(&problem, &ctx, &n0, &q);
            let (g2, h2, phi2) = (ext.gradient().to_vec(), ext.hessian().to_vec(), ext.phi);
            assert_eq!(phi1, phi2);
            assert!(max_abs_diff(&g1, &g2) < 1e-12, "gradient, derivatives given: {given}");
            assert!(max_abs_diff(&h1, &h2) < 1e-12, "Hessian, derivatives given: {given}");
            let (mut g, mut h) = (vec![0.0; n], vec![0.0; n * n]);
            grad(&q, &mut g);
            hess(&q, &mut h);
            let gw: Vec<f64> = g.iter().map(|v| 0.7 * v).collect();
            let hw: Vec<f64> = h.iter().map(|v| 0.7 * v).collect();
            assert!(max_abs_diff(&g1, &gw) < 1e-7, "gradient vs closed form, given: {given}");
            // The extended model stores the Hessian column-major; it is symmetric.
            assert!(max_abs_diff(&h1, &hw) < 1e-4, "Hessian vs closed form, given: {given}");
        }
    }
}

/// A controller whose posture term is a [`FunctionTerm`] (value only: finite differences) follows
/// the same commands as with the built-in [`Posture`], to the accuracy of the differences.
#[test]
fn controller_with_a_function_term_follows_the_built_in_one() {
    let chain = elude::model::robots::arm7();
    let n = chain.dof();
    let q0 = vec![0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0];
    let rest = vec![0.0, 0.5, 0.0, -1.5, 0.0, 1.0, 0.0];
    let controller = |objective: Objective| {
        let problem = Problem { chain: chain.clone(), task: Task::Position, objective };
        let settings = ControllerSettings::new(Settings::default(), LimitSettings::default(), 0.001);
        Controller::new(problem, settings, &q0).unwrap()
    };
    let built_in = Objective::new()
        .with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap())
        .unwrap()
        .with(0.05, Posture::new(vec![1.0; n], rest.clone()).unwrap())
        .unwrap();
    let r = rest.clone();
    let value = move |q: &[f64]| 0.5 * q.iter().zip(&r).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
    let function = Objective::new()
        .with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap())
        .unwrap()
        .with(0.05, FunctionTerm::new("posture", n, Box::new(value), None, None).unwrap())
        .unwrap();
    let (mut a, mut b) = (controller(built_in), controller(function));
    let tip = tip_pose(&chain, &q0).unwrap();
    let mut worst = 0.0f64;
    let mut moved = 0.0f64;
    for k in 1..=300 {
        let s = k as f64 * 0.001;
        let target = Target::at([tip.p[0] - 0.1 * s, tip.p[1] + 0.2 * s, tip.p[2]]);
        let (ta, tb) = (a.step(&target), b.step(&target));
        assert_eq!(ta.status, tb.status, "tick {k}");
        worst = worst.max(max_abs_diff(a.q(), b.q()));
        moved = moved.max(max_abs_diff(a.q(), &q0));
    }
    assert!(moved > 0.01, "the arm moved ({moved} rad)");
    assert!(worst < 1e-6, "commands differ by {worst:e} rad");
}

#[test]
fn zero_joints_is_an_error() {
    let e = FunctionTerm::new("phi", 0, Box::new(|_: &[f64]| 0.0), None, None).unwrap_err();
    assert!(e.to_string().contains("at least 1"), "{e}");
}
