//! The orientation error `log(R_d Rᵀ)` at every angle, π included: it is the principal rotation
//! vector (checked through `exp(e)·R = R_d`), its dual first and second derivatives along curves in
//! SO(3) equal central finite differences on both sides of the branch switch at π/2, across the
//! choice of axis index and at the cut π itself, it stays finite on slightly non-orthonormal inputs,
//! `continuous_rotation_vector` unwraps a sweep through π, and on the 7-joint arm a pose target turned
//! by π about the tool axis is reached (`Solver::solve` and `Tracker`), also from a configuration whose
//! tip is a half turn from the base frame (the solver's reference basis is taken there).

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use approx::assert_relative_eq;
use elude::control::path::Path;
use elude::control::tracker::Tracker;
use elude::inverse::extended::{EvalContext, Extended, Problem};
use elude::inverse::objective::{MinDisplacement, Objective, SampleInfo};
use elude::inverse::solver::{Settings, Solver, Status};
use elude::inverse::task::{Target, Task, continuous_rotation_vector, orientation_error};
use elude::scalar::{Dual64, HyperDual64, IDENTITY, Mat3, Scalar, Vec3, axis_angle, lift33, mat_mul};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A uniformly random unit vector.
fn unit(rng: &mut ChaCha8Rng) -> Vec3<f64> {
    loop {
        let v: Vec3<f64> = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = norm(&v);
        if n > 0.1 && n <= 1.0 {
            return v.map(|x| x / n);
        }
    }
}

fn norm(v: &Vec3<f64>) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `exp([w]×)`.
fn exp(w: &Vec3<f64>) -> Mat3<f64> {
    let n = norm(w);
    if n == 0.0 { IDENTITY } else { axis_angle(&w.map(|x| x / n), n) }
}

/// A random rotation.
fn rotation(rng: &mut ChaCha8Rng) -> Mat3<f64> {
    let u = unit(rng);
    axis_angle(&u, rng.random_range(0.0..PI))
}

/// Largest entry of `|a − b|`.
fn mat_diff(a: &Mat3<f64>, b: &Mat3<f64>) -> f64 {
    (0..9).map(|k| (a[k / 3][k % 3] - b[k / 3][k % 3]).abs()).fold(0.0, f64::max)
}

/// A curve `R(s) = R₀ · exp(s ω)` and the desired `R_d`: `e(s) = log(R_d R(s)ᵀ)`.
struct Curve {
    rd: Mat3<f64>,
    r0: Mat3<f64>,
    omega: Vec3<f64>,
}

impl Curve {
    /// `R₀ exp(s ω)` over a scalar (the Rodrigues formula differentiates in `s`).
    fn r<T: Scalar>(&self, s: T) -> Mat3<T> {
        let n = norm(&self.omega);
        let axis = self.omega.map(|x| x / n);
        mat_mul(&lift33(&self.r0), &axis_angle(&axis, s * n))
    }

    fn value(&self, s: f64) -> Vec3<f64> {
        orientation_error(&self.rd, &self.r(s))
    }

    /// `e`, `de/ds` on `Dual64`.
    fn dual(&self, s: f64) -> (Vec3<f64>, Vec3<f64>) {
        let e = orientation_error(&self.rd, &self.r(Dual64::new(s, 1.0)));
        (e.map(|x| x.re), e.map(|x| x.eps))
    }

    /// `e`, `de/ds`, `d²e/ds²` on `HyperDual64`.
    fn hyper(&self, s: f64) -> (Vec3<f64>, Vec3<f64>, Vec3<f64>) {
        let e = orientation_error(&self.rd, &self.r(HyperDual64::new(s, 1.0, 1.0, 0.0)));
        (e.map(|x| x.re), e.map(|x| x.eps1), e.map(|x| x.eps1eps2))
    }

    /// Central differences of the values at `s`, each sample taken on the branch of the value at `s`
    /// (`continuous_rotation_vector`), so that steps across the cut at π measure the smooth branch:
    /// (first derivative with step `h1`, second derivative with step `h2`).
    fn finite_differences(&self, s: f64, h1: f64, h2: f64) -> (Vec3<f64>, Vec3<f64>) {
        let e0 = self.value(s);
        let at = |t: f64| continuous_rotation_vector(&e0, self.value(t));
        let (p1, m1) = (at(s + h1), at(s - h1));
        let (p2, m2) = (at(s + h2), at(s - h2));
        let d1 = std::array::from_fn(|a| (p1[a] - m1[a]) / (2.0 * h1));
        let d2 = std::array::from_fn(|a| (p2[a] - 2.0 * e0[a] + m2[a]) / (h2 * h2));
        (d1, d2)
    }
}

/// A random curve whose relative rotation `R_d R(0)ᵀ` is the rotation by `alpha` about a random axis
/// (or `axis` when given).
fn curve_at(rng: &mut ChaCha8Rng, alpha: f64, axis: Option<Vec3<f64>>) -> Curve {
    let r0 = rotation(rng);
    let u = axis.unwrap_or_else(|| unit(rng));
    let rd = mat_mul(&axis_angle(&u, alpha), &r0);
    let omega = unit(rng).map(|x| x * rng.random_range(0.3..2.0));
    Curve { rd, r0, omega }
}

/// Max relative error of the dual (first) and hyper-dual (first, second) derivatives against central
/// differences at `s = 0`; also checks that the two dual types agree with each other and with the
/// `f64` value, and that everything is finite.
fn derivative_errors(curve: &Curve) -> (f64, f64) {
    let e = curve.value(0.0);
    let (e1, d1) = curve.dual(0.0);
    let (e2, h1, h2) = curve.hyper(0.0);
    for x in e.iter().chain(&d1).chain(&h1).chain(&h2) {
        assert!(x.is_finite(), "non-finite value or derivative: {e:?} {d1:?} {h1:?} {h2:?}");
    }
    assert_relative_eq!(e.as_slice(), e1.as_slice(), epsilon = 1e-15, max_relative = 1e-14);
    assert_relative_eq!(e.as_slice(), e2.as_slice(), epsilon = 1e-15, max_relative = 1e-14);
    assert_relative_eq!(d1.as_slice(), h1.as_slice(), epsilon = 1e-14, max_relative = 1e-12);
    let (fd1, fd2) = curve.finite_differences(0.0, 1e-5, 2e-4);
    (common::rel_err(&d1, &fd1).max(common::rel_err(&h1, &fd1)), common::rel_err(&h2, &fd2))
}

#[test]
fn value_is_the_principal_rotation_vector_at_every_angle() {
    let mut rng = common::rng(101);
    let special = [0.0, 1e-9, 1e-4, FRAC_PI_2, 3.0, PI - 1e-6, PI - 1e-9, PI];
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    let s3 = 1.0 / 3f64.sqrt();
    let mut axes = vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [s2, s2, 0.0], [s3, -s3, s3]];
    axes.extend((0..40).map(|_| unit(&mut rng)));
    let mut cases: Vec<(Vec3<f64>, f64)> =
        axes.iter().flat_map(|u| special.iter().map(move |&t| (*u, t))).collect();
    cases.extend((0..2000).map(|_| (unit(&mut rng), rng.random_range(0.0..PI))));
    let mut worst: f64 = 0.0;
    for (u, theta) in cases {
        let rd = axis_angle(&u, theta);
        let e = orientation_error(&rd, &IDENTITY);
        let n = norm(&e);
        assert!(n <= PI + 1e-15, "{u:?} {theta}: |e| = {n}");
        if theta > 0.0 {
            // exp(e) reproduces the rotation
            assert!(mat_diff(&exp(&e), &rd) < 1e-12, "{u:?} {theta}: {e:?}");
        }
        if theta == PI {
            // ±πu both represent the rotation by π
            assert_relative_eq!(n, PI, max_relative = 1e-14);
            let sign = if e[0] * u[0] + e[1] * u[1] + e[2] * u[2] >= 0.0 { 1.0 } else { -1.0 };
            let expected = u.map(|x| sign * PI * x);
            assert_relative_eq!(e.as_slice(), expected.as_slice(), epsilon = 1e-12);
        } else {
            let expected = u.map(|x| theta * x);
            worst = worst.max(common::rel_err(&e, &expected));
            assert_relative_eq!(e.as_slice(), expected.as_slice(), epsilon = 1e-12);
        }
    }
    eprintln!("worst |e − θu| below π: {worst:e}");
    // The brief's example: π about x from the identity is [π, 0, 0] (the sign convention at the cut).
    let e = orientation_error(&axis_angle(&[1.0, 0.0, 0.0], PI), &IDENTITY);
    assert_relative_eq!(e.as_slice(), [PI, 0.0, 0.0].as_slice(), epsilon = 1e-15);
}

#[test]
fn exp_of_the_error_carries_the_current_orientation_onto_the_desired_one() {
    let mut rng = common::rng(102);
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let r = rotation(&mut rng);
        let u = unit(&mut rng);
        let theta = match k % 4 {
            0 => rng.random_range(0.0..PI),
            1 => PI - rng.random_range(0.0..1e-5),
            2 => PI,
            _ => FRAC_PI_2 + rng.random_range(-1e-9..1e-9),
        };
        let rd = mat_mul(&axis_angle(&u, theta), &r);
        let e = orientation_error(&rd, &r);
        assert_relative_eq!(norm(&e), theta, epsilon = 1e-12);
        let d = mat_diff(&mat_mul(&exp(&e), &r), &rd);
        worst = worst.max(d);
        assert!(d < 1e-12, "θ = {theta}: exp(e)·R − R_d = {d:e}");
    }
    eprintln!("worst |exp(e)·R − R_d|: {worst:e}");
}

#[test]
fn dual_derivatives_match_finite_differences_at_every_angle() {
    let mut rng = common::rng(103);
    for alpha in [0.0, 1e-9, 1e-3, 0.7, FRAC_PI_2 - 1e-7, FRAC_PI_2, FRAC_PI_2 + 1e-7, 2.2, 3.0, PI - 1e-6] {
        let (mut w1, mut w2): (f64, f64) = (0.0, 0.0);
        for _ in 0..300 {
            let (d1, d2) = derivative_errors(&curve_at(&mut rng, alpha, None));
            w1 = w1.max(d1);
            w2 = w2.max(d2);
        }
        eprintln!("α = {alpha}: worst relative error first {w1:e}, second {w2:e}");
        assert!(w1 <= 1e-6 && w2 <= 1e-6, "α = {alpha}: first {w1:e}, second {w2:e}");
    }
}

#[test]
fn at_exactly_pi_values_and_derivatives_are_finite_and_those_of_the_branch() {
    let mut rng = common::rng(104);
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    let mut axes = vec![[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [s2, 0.0, -s2]];
    axes.extend((0..200).map(|_| unit(&mut rng)));
    let (mut w1, mut w2): (f64, f64) = (0.0, 0.0);
    for u in axes {
        for _ in 0..5 {
            let curve = curve_at(&mut rng, PI, Some(u));
            assert_relative_eq!(norm(&curve.value(0.0)), PI, max_relative = 1e-14);
            let (d1, d2) = derivative_errors(&curve);
            w1 = w1.max(d1);
            w2 = w2.max(d2);
        }
    }
    eprintln!("at π: worst relative error first {w1:e}, second {w2:e}");
    assert!(w1 <= 1e-6 && w2 <= 1e-6, "first {w1:e}, second {w2:e}");
}

#[test]
fn exact_right_angles_and_half_turns_have_finite_derivatives() {
    // Integer matrices: cos θ is exactly 0 (right angles) or −1 with a zero skew part (half turns, one
    // of them about a tied axis (1, 1, 0)/√2); the curves start at R(0) = I exactly.
    let mut rng = common::rng(109);
    let exact: [Mat3<f64>; 7] = [
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
        [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    ];
    let (mut w1, mut w2): (f64, f64) = (0.0, 0.0);
    for rd in exact {
        let e = orientation_error(&rd, &IDENTITY);
        assert!(mat_diff(&exp(&e), &rd) < 1e-15, "{rd:?}: {e:?}");
        for _ in 0..50 {
            let omega = unit(&mut rng).map(|x| x * rng.random_range(0.3..2.0));
            let (d1, d2) = derivative_errors(&Curve { rd, r0: IDENTITY, omega });
            w1 = w1.max(d1);
            w2 = w2.max(d2);
        }
    }
    eprintln!("exact matrices: worst relative error first {w1:e}, second {w2:e}");
    assert!(w1 <= 1e-6 && w2 <= 1e-6, "first {w1:e}, second {w2:e}");
}

#[test]
fn the_choice_of_axis_index_does_not_matter() {
    // Axes with two equal largest components: the index of the largest diagonal of B = u uᵀ switches
    // between the finite-difference samples, which must still match the derivatives.
    let mut rng = common::rng(105);
    let tied = [[1.0, 1.0, 0.4], [1.0, -1.0, 0.2], [0.3, 1.0, 1.0], [1.0, 1.0, 1.0]];
    let (mut w1, mut w2): (f64, f64) = (0.0, 0.0);
    for t in tied {
        let n = norm(&t);
        let u = t.map(|x| x / n);
        for alpha in [FRAC_PI_2, 2.0, 3.0, PI - 1e-6, PI] {
            for _ in 0..50 {
                let (d1, d2) = derivative_errors(&curve_at(&mut rng, alpha, Some(u)));
                w1 = w1.max(d1);
                w2 = w2.max(d2);
            }
        }
    }
    eprintln!("tied axes: worst relative error first {w1:e}, second {w2:e}");
    assert!(w1 <= 1e-6 && w2 <= 1e-6, "first {w1:e}, second {w2:e}");
}

#[test]
fn value_and_derivatives_are_continuous_across_the_branch_threshold() {
    // Curves whose relative angle grows through π/2 at s = 0 (rate ≥ 0.5): at s = ±δ the two branches
    // (skew part below π/2, symmetric part above) are used.
    let mut rng = common::rng(106);
    let delta = 1e-7;
    let mut worst = [0.0f64; 3];
    for _ in 0..500 {
        let r0 = rotation(&mut rng);
        let u = unit(&mut rng);
        let rd = mat_mul(&axis_angle(&u, FRAC_PI_2), &r0);
        // R(s) = R₀ exp(s ω) with R₀ ω = −(u + ½ r): R_d R(s)ᵀ = exp(π/2 u) exp(s (u + ½ r)).
        let r = unit(&mut rng).map(|x| 0.5 * rng.random_range(0.0..1.0) * x);
        let w = [u[0] + r[0], u[1] + r[1], u[2] + r[2]];
        let omega = std::array::from_fn(|j| -(r0[0][j] * w[0] + r0[1][j] * w[1] + r0[2][j] * w[2]));
        let curve = Curve { rd, r0, omega };
        let (em, d1m, d2m) = curve.hyper(-delta);
        let (ep, d1p, d2p) = curve.hyper(delta);
        assert!(norm(&em) < FRAC_PI_2 && norm(&ep) > FRAC_PI_2, "{em:?} {ep:?}");
        let (_, d1) = curve.dual(0.0);
        let slope: Vec3<f64> = std::array::from_fn(|a| (ep[a] - em[a]) / (2.0 * delta));
        worst[0] = worst[0].max(common::rel_err(&slope, &d1));
        worst[1] = worst[1].max(common::rel_err(&d1p, &d1m));
        worst[2] = worst[2].max(common::rel_err(&d2p, &d2m));
    }
    eprintln!(
        "across π/2 (δ = {delta:e}): value jump/slope {:e}, first {:e}, second {:e}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst.iter().all(|&w| w <= 1e-6), "{worst:?}");
}

#[test]
fn slightly_non_orthonormal_inputs_give_finite_values_and_derivatives() {
    let mut rng = common::rng(107);
    for alpha in [0.0, 1e-9, FRAC_PI_2, 3.0, PI - 1e-9, PI] {
        for _ in 0..300 {
            let mut curve = curve_at(&mut rng, alpha, None);
            let size = [1e-15, 1e-12, 1e-9][rng.random_range(0..3)];
            for row in curve.rd.iter_mut() {
                for x in row.iter_mut() {
                    *x += rng.random_range(-size..size);
                }
            }
            let (e, d1, d2) = curve.hyper(0.0);
            for x in e.iter().chain(&d1).chain(&d2) {
                assert!(x.is_finite(), "α = {alpha}, defect {size:e}: {e:?} {d1:?} {d2:?}");
            }
            assert!((norm(&e) - alpha).abs() < 1e-6, "α = {alpha}: |e| = {}", norm(&e));
        }
    }
    // The identity itself, and a trace slightly above 3.
    let mut r = IDENTITY;
    r[0][0] += 1e-15;
    let e = orientation_error(&IDENTITY, &r);
    assert!(e.iter().all(|x| x.is_finite()));
}

#[test]
fn continuous_rotation_vector_winds_through_pi() {
    let mut rng = common::rng(108);
    for sweep in [(3.0, 3.3, 301), (0.05, 12.5, 1246)] {
        for _ in 0..20 {
            let u = unit(&mut rng);
            let (a0, a1, count) = sweep;
            let step = (a1 - a0) / (count - 1) as f64;
            let mut previous = orientation_error(&axis_angle(&u, a0), &IDENTITY);
            let (mut raw_jump, mut jump): (f64, f64) = (0.0, 0.0);
            let mut raw_previous = previous;
            for k in 1..count {
                let a = a0 + k as f64 * step;
                let rd = axis_angle(&u, a);
                let e = orientation_error(&rd, &IDENTITY);
                let out = continuous_rotation_vector(&previous, e);
                raw_jump = raw_jump.max(norm(&std::array::from_fn(|j| e[j] - raw_previous[j])));
                jump = jump.max(norm(&std::array::from_fn(|j| out[j] - previous[j])));
                // the same rotation, and the unwrapped angle times the fixed axis
                assert!(mat_diff(&exp(&out), &rd) < 1e-12, "a = {a}: {out:?}");
                let expected = u.map(|x| a * x);
                assert_relative_eq!(out.as_slice(), expected.as_slice(), epsilon = 1e-9);
                previous = out;
                raw_previous = e;
            }
            assert!(raw_jump > 6.0, "the principal vector flips at π: {raw_jump}");
            assert!(jump <= step * (1.0 + 1e-9), "largest step {jump} for an angle step {step}");
        }
    }
    // The identity takes the direction of the previous vector; a non-finite previous leaves e as is.
    let p = [0.0, 0.0, 6.2];
    let out = continuous_rotation_vector(&p, [0.0; 3]);
    assert_relative_eq!(out.as_slice(), [0.0, 0.0, std::f64::consts::TAU].as_slice(), epsilon = 1e-15);
    assert_eq!(continuous_rotation_vector(&[f64::NAN; 3], [0.1, 0.2, 0.3]), [0.1, 0.2, 0.3]);
}

/// The arm7 problem with a minimum-displacement objective, the tip at `q0`, and the target turned by
/// π about the tool's own z axis.
fn arm7_half_turn() -> (Problem, Vec<f64>, Target) {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let q0 = vec![-0.3, 0.7, 0.2, -1.5, 0.2, 0.8, 0.3];
    let tip = elude::kinematics::forward::tip_pose(&chain, &q0).unwrap();
    let rotation = mat_mul(&tip.r, &axis_angle(&[0.0, 0.0, 1.0], PI));
    let objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 7]).unwrap()).unwrap();
    (Problem { chain, task: Task::Pose, objective }, q0, Target { position: tip.p, rotation })
}

#[test]
fn arm7_reaches_a_target_turned_by_pi_about_the_tool_axis() {
    let (mut problem, q0, target) = arm7_half_turn();
    let tip = elude::kinematics::forward::tip_pose(&problem.chain, &q0).unwrap();
    let e0 = Task::Pose.error(&target, &tip);
    assert_relative_eq!(e0.orientation, PI, max_relative = 1e-12);
    let settings = Settings { n_max: 200, ..Settings::default() };

    // One solve from q0.
    let mut solver = Solver::new(&problem, settings, &q0).unwrap();
    let mut q = q0.clone();
    let report = solver.solve(
        &mut problem,
        &target,
        &SampleInfo { k: 1, t: 1e-3, q_prev: &q0, obstacles: &[] },
        &mut q,
    );
    let reached = elude::kinematics::forward::tip_pose(&problem.chain, &q).unwrap();
    let err = Task::Pose.error(&target, &reached);
    let dq: Vec<f64> = q.iter().zip(&q0).map(|(a, b)| a - b).collect();
    eprintln!("solve from q0: {report:?}, error {err:?}, q − q0 = {dq:?}");
    assert!(report.residual.is_finite() && report.initial_residual.is_finite(), "{report:?}");
    assert!(!matches!(report.status, Status::Singular | Status::NonFinite), "{report:?}");
    assert!(q.iter().all(|v| v.is_finite()));

    // A tracker holding the tip position with the turned orientation, with the paper's unlimited
    // method: the half turn in one sample (with the joint limits enforced it takes about a second,
    // tested in tests/controller_faults.rs and tests/safe_scenarios.rs).
    let path = Path::Fixed { point: target.position, duration: 0.02 };
    let traj = Tracker::new(problem, settings, path, 1e-3, &q0, Some(target.rotation))
        .unwrap()
        .with_limits(&elude::control::LimitSettings::unenforced())
        .unwrap()
        .run();
    let statuses: Vec<(usize, &str, usize)> = traj.samples[1..]
        .iter()
        .map(|s| (s.k, s.status().map_or("-", |st| st.name()), s.report.map_or(0, |r| r.iterations)))
        .collect();
    eprintln!("tracker: (k, status, iterations) {statuses:?}");
    assert!(traj.q.iter().chain(&traj.x).all(|v| v.is_finite()));
    for s in &traj.samples[1..] {
        assert!(s.error.position.is_finite() && s.error.orientation.is_finite(), "{s:?}");
        let r = s.report.unwrap();
        assert!(r.residual.is_finite(), "{s:?}");
        assert!(!matches!(r.status, Status::Singular | Status::NonFinite), "{s:?}");
    }
    let best = traj.samples[1..].iter().map(|s| s.error.orientation).fold(f64::INFINITY, f64::min);
    let last = traj.samples.last().unwrap().error;
    eprintln!("tracker: best orientation error {best:e} rad, last {last:?}");
    assert!(best < 1e-6, "orientation error never below 1e-6: best {best:e}");
    assert!(last.orientation < 1e-6 && last.position < 1e-6, "{last:?}");
}

#[test]
fn solver_starts_with_the_tip_at_a_half_turn_from_the_base_frame() {
    // Solver::new takes the reference null-space basis from the task Jacobian at an identity target,
    // whose orientation rows are the derivatives of log(R(q0)ᵀ): with the joints 3 and 5 at 0 the tip
    // orientation is Rz(q₁) Ry(q₂ − q₄ + q₆) Rz(q₇), a half turn when q₂ − q₄ + q₆ = π.
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let q0 = vec![-0.3, 0.7, 0.0, -1.5, 0.0, PI - 2.2, 0.3];
    let tip = elude::kinematics::forward::tip_pose(&chain, &q0).unwrap();
    let trace = tip.r[0][0] + tip.r[1][1] + tip.r[2][2];
    assert_relative_eq!(trace, -1.0, epsilon = 1e-14);
    let objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 7]).unwrap()).unwrap();
    let mut problem = Problem { chain, task: Task::Pose, objective };
    let mut solver = Solver::new(&problem, Settings::default(), &q0).unwrap();
    // The basis spans the self-motion space: J N₀ = 0, with J taken at a target equal to the tip
    // (zero orientation error, so its rows are minus the tip's geometric Jacobian).
    let mut ext = Extended::new(7, 6);
    let here = Target { position: tip.p, rotation: tip.r };
    ext.first_order(&problem, &EvalContext { target: &here, q_prev: &q0, t: 0.0 }, &q0);
    let jac = ext.task_jacobian();
    let basis = solver.basis();
    let scale = jac.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..basis.ncols() {
        let c = basis.column(col);
        let worst =
            (0..6).map(|a| (0..7).map(|j| jac[a + 6 * j] * c[j]).sum::<f64>().abs()).fold(0.0, f64::max);
        eprintln!("|J N₀| column {col}: {worst:e} (|J|max {scale:.3}, |N₀ column| {:.3})", c.norm());
        assert!(worst < 1e-12 * scale * c.norm(), "{worst:e}");
    }
    let target = Target {
        position: [tip.p[0] + 0.01, tip.p[1] - 0.01, tip.p[2]],
        rotation: mat_mul(&tip.r, &axis_angle(&[0.6, 0.0, 0.8], 0.1)),
    };
    let mut q = q0.clone();
    let report = solver.solve(
        &mut problem,
        &target,
        &SampleInfo { k: 1, t: 1e-3, q_prev: &q0, obstacles: &[] },
        &mut q,
    );
    eprintln!("from a half-turn tip orientation: {report:?}");
    assert_eq!(report.status, Status::Converged, "{report:?}");
}
