//! Sphere and capsule distances (`elude::avoidance::pair_distance`): values against an independent brute-force
//! minimisation, first derivatives (Dual64) and second derivatives (HyperDual64) with respect to all
//! endpoint coordinates against central finite differences, over seeded random poses: general,
//! crossing, near-parallel (1e-6 ..= 1e-3 rad), exactly parallel offset along the axis, and
//! sphere–capsule with the foot inside and clamped at either end.
//!
//! Finite differences use the 5-point central stencil `(8(f(h) − f(−h)) − (f(2h) − f(−2h)))/(12h)`;
//! the Hessian's reference is that stencil applied to the (already checked) Dual64 gradient. A sample
//! whose stencil crosses a branch of the closest-point computation (a parameter reaching 0 or 1,
//! where the distance is only C¹) is skipped and counted. Errors are normwise per sample:
//! `max |AD − FD| / max |FD|`.

use approx::assert_abs_diff_eq;
use elude::avoidance::pair_distance::{
    ClosestKind, capsule_capsule, point_segment_closest, point_segment_distance2, segment_segment_closest,
    segment_segment_distance, segment_segment_distance2, sphere_capsule, sphere_sphere,
};
use elude::scalar::{Dual64, HyperDual64, Scalar};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type V = [f64; 3];

fn at(p: &V, s: f64, q: &V) -> V {
    [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1]), p[2] + s * (q[2] - p[2])]
}
fn dist(a: &V, b: &V) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
fn add(a: &V, s: f64, b: &V) -> V {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
fn cross(a: &V, b: &V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn unit(a: V) -> V {
    let n = dist(&a, &[0.0; 3]);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Minimum of a convex function on `[0, 1]`: dense sampling, then golden-section search in the
/// bracket around the best sample.
fn min01(f: impl Fn(f64) -> f64, samples: usize) -> f64 {
    let (mut best, mut bi) = (f64::INFINITY, 0);
    for i in 0..=samples {
        let v = f(i as f64 / samples as f64);
        if v < best {
            (best, bi) = (v, i);
        }
    }
    let (mut lo, mut hi) =
        ((bi.max(1) - 1) as f64 / samples as f64, ((bi + 1).min(samples)) as f64 / samples as f64);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..120 {
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    best.min(f1).min(f2).min(f(lo)).min(f(hi))
}

/// Brute-force distance from a point to a segment.
fn brute_point_segment(p: &V, a: &V, b: &V) -> f64 {
    min01(|t| dist(p, &at(a, t, b)), 64)
}

/// Brute-force distance between two segments: `min_s min_t ‖P₁(s) − P₂(t)‖`, both by sampling and
/// golden section (the inner minimum of a jointly convex function is convex in `s`).
fn brute_segments(p1: &V, q1: &V, p2: &V, q2: &V) -> f64 {
    min01(|s| brute_point_segment(&at(p1, s, q1), p2, q2), 200)
}

/// The pair of problems with their variables flattened.
#[derive(Clone, Copy, Debug)]
enum Case {
    /// `x = [a1, b1, a2, b2]`.
    CapCap { r1: f64, r2: f64 },
    /// `x = [c, a, b]`.
    SphCap { rs: f64, rc: f64 },
    /// `x = [c1, c2]`.
    SphSph { r1: f64, r2: f64 },
}

fn v3<T: Copy>(x: &[T], i: usize) -> [T; 3] {
    [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
}

impl Case {
    fn n(&self) -> usize {
        match self {
            Case::CapCap { .. } => 12,
            Case::SphCap { .. } => 9,
            Case::SphSph { .. } => 6,
        }
    }
    fn eval<T: Scalar>(&self, x: &[T]) -> T {
        match *self {
            Case::CapCap { r1, r2 } => capsule_capsule(&v3(x, 0), &v3(x, 1), r1, &v3(x, 2), &v3(x, 3), r2),
            Case::SphCap { rs, rc } => sphere_capsule(&v3(x, 0), rs, &v3(x, 1), &v3(x, 2), rc),
            Case::SphSph { r1, r2 } => sphere_sphere(&v3(x, 0), r1, &v3(x, 1), r2),
        }
    }
    /// The branch: the states (0, interior, 1) of the closest-point parameters.
    fn branch(&self, x: &[f64]) -> (u8, u8) {
        let st = |v: f64| {
            if v == 0.0 {
                0
            } else if v == 1.0 {
                2
            } else {
                1
            }
        };
        match self {
            Case::CapCap { .. } => {
                let cl = segment_segment_closest(&v3(x, 0), &v3(x, 1), &v3(x, 2), &v3(x, 3));
                (st(cl.s), st(cl.t))
            }
            Case::SphCap { .. } => (st(point_segment_closest(&v3(x, 0), &v3(x, 1), &v3(x, 2))), 0),
            Case::SphSph { .. } => (0, 0),
        }
    }
    fn brute(&self, x: &[f64]) -> f64 {
        match *self {
            Case::CapCap { r1, r2 } => brute_segments(&v3(x, 0), &v3(x, 1), &v3(x, 2), &v3(x, 3)) - r1 - r2,
            Case::SphCap { rs, rc } => brute_point_segment(&v3(x, 0), &v3(x, 1), &v3(x, 2)) - rs - rc,
            Case::SphSph { r1, r2 } => dist(&v3(x, 0), &v3(x, 1)) - r1 - r2,
        }
    }
}

fn dual_gradient(case: &Case, x: &[f64]) -> Vec<f64> {
    (0..case.n())
        .map(|i| {
            let xd: Vec<Dual64> =
                (0..case.n()).map(|k| Dual64::new(x[k], f64::from(u8::from(k == i)))).collect();
            case.eval(&xd).eps
        })
        .collect()
}

fn hyper_hessian(case: &Case, x: &[f64]) -> Vec<Vec<f64>> {
    let n = case.n();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let xd: Vec<HyperDual64> = (0..n)
                        .map(|k| {
                            HyperDual64::new(
                                x[k],
                                f64::from(u8::from(k == i)),
                                f64::from(u8::from(k == j)),
                                0.0,
                            )
                        })
                        .collect();
                    let v = case.eval(&xd);
                    assert_abs_diff_eq!(v.re, case.eval(x), epsilon = 1e-14);
                    v.eps1eps2
                })
                .collect()
        })
        .collect()
}

/// 5-point central difference of `f` (a vector function) along coordinate `i`.
fn fd(x: &[f64], i: usize, h: f64, f: impl Fn(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let shifted = |k: f64| {
        let mut y = x.to_vec();
        y[i] += k * h;
        f(&y)
    };
    let (p1, m1, p2, m2) = (shifted(1.0), shifted(-1.0), shifted(2.0), shifted(-2.0));
    (0..p1.len()).map(|k| (8.0 * (p1[k] - m1[k]) - (p2[k] - m2[k])) / (12.0 * h)).collect()
}

/// Whether the stencil along every coordinate stays on the branch of `x`.
fn same_branch(case: &Case, x: &[f64], h: f64) -> bool {
    let b0 = case.branch(x);
    (0..case.n()).all(|i| {
        [-2.0, -1.0, 1.0, 2.0].iter().all(|k| {
            let mut y = x.to_vec();
            y[i] += k * h;
            case.branch(&y) == b0
        })
    })
}

#[derive(Default, Debug)]
struct Figures {
    samples: usize,
    skipped: usize,
    value: f64,
    grad: f64,
    hess: f64,
    hess_max: f64,
}

impl Figures {
    /// Checks value, gradient and Hessian at `x`, with finite-difference step `h`.
    fn check(&mut self, case: &Case, x: &[f64], h: f64) {
        self.check_steps(case, x, &[h]);
    }

    /// As [`Figures::check`], keeping for the gradient and for the Hessian the step of `steps` (among
    /// those whose stencil stays on the branch) whose finite differences agree best (for ill-conditioned near-parallel pairs, where the usable
    /// window between truncation and rounding errors is narrow and its place is not known a priori).
    fn check_steps(&mut self, case: &Case, x: &[f64], steps: &[f64]) {
        let v = case.eval(x);
        let vb = case.brute(x);
        assert!((v - vb).abs() <= 1e-9, "{case:?} value {v} vs brute force {vb} at {x:?}");
        self.value = self.value.max((v - vb).abs());
        let steps: Vec<f64> = steps.iter().copied().filter(|&h| same_branch(case, x, h)).collect();
        if steps.is_empty() {
            self.skipped += 1;
            return;
        }
        self.samples += 1;
        let g = dual_gradient(case, x);
        let hh = hyper_hessian(case, x);
        let hmax = hh.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let (mut ge_best, mut he_best, mut hs_best) = (f64::INFINITY, f64::INFINITY, 0.0);
        for &h in &steps {
            let mut ge: f64 = 0.0;
            let mut gs: f64 = 0.0;
            let mut he: f64 = 0.0;
            let mut hs: f64 = 0.0;
            for i in 0..case.n() {
                let gfd = fd(x, i, h, |y| vec![case.eval(y)])[0];
                ge = ge.max((g[i] - gfd).abs());
                gs = gs.max(gfd.abs());
                let hfd = fd(x, i, h, |y| dual_gradient(case, y));
                for j in 0..case.n() {
                    assert!(hh[i][j].is_finite());
                    assert_abs_diff_eq!(hh[i][j], hh[j][i], epsilon = 1e-9 * (1.0 + hmax));
                    he = he.max((hh[i][j] - hfd[j]).abs());
                    hs = hs.max(hfd[j].abs());
                }
            }
            ge_best = ge_best.min(ge / gs.max(1e-300));
            if he / hs.max(1e-300) < he_best {
                (he_best, hs_best) = (he / hs.max(1e-300), hs);
            }
        }
        let (ge, he) = (ge_best, he_best);
        assert!(ge < 1e-6, "{case:?} gradient relative error {ge:e} at {x:?}");
        assert!(he < 1e-6, "{case:?} Hessian relative error {he:e} (max |H| {hs_best:e}) at {x:?}");
        self.grad = self.grad.max(ge);
        self.hess = self.hess.max(he);
        self.hess_max = self.hess_max.max(hs_best);
    }
    fn report(&self, name: &str) {
        println!(
            "{name}: {} samples checked ({} skipped at a branch), worst |value − brute| {:.1e} m, worst \
             relative error gradient {:.1e}, Hessian {:.1e} (largest |H| {:.1e})",
            self.samples, self.skipped, self.value, self.grad, self.hess, self.hess_max
        );
        assert!(self.skipped * 10 <= self.samples, "{name}: too many samples skipped");
    }
}

fn rand_point(rng: &mut ChaCha8Rng) -> V {
    [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)]
}
fn rand_unit(rng: &mut ChaCha8Rng) -> V {
    loop {
        let v = rand_point(rng);
        let n = dist(&v, &[0.0; 3]);
        if n > 0.05 && n < 0.5 {
            return unit(v);
        }
    }
}
/// A unit vector perpendicular to `u`.
fn rand_perp(rng: &mut ChaCha8Rng, u: &V) -> V {
    unit(cross(u, &rand_unit(rng)))
}
/// `u` rotated by `angle` towards the unit `w ⟂ u`.
fn tilt(u: &V, w: &V, angle: f64) -> V {
    let (s, c) = angle.sin_cos();
    [c * u[0] + s * w[0], c * u[1] + s * w[1], c * u[2] + s * w[2]]
}
fn flat(p: &[V]) -> Vec<f64> {
    p.iter().flatten().copied().collect()
}
fn radii(rng: &mut ChaCha8Rng) -> (f64, f64) {
    (rng.random_range(0.0..0.1), rng.random_range(0.0..0.1))
}

#[test]
fn capsule_capsule_general_poses() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut fig = Figures::default();
    let mut kinds = [0usize; 4];
    for _ in 0..300 {
        let (p1, q1, p2, q2) =
            (rand_point(&mut rng), rand_point(&mut rng), rand_point(&mut rng), rand_point(&mut rng));
        let (r1, r2) = radii(&mut rng);
        let kind = segment_segment_closest(&p1, &q1, &p2, &q2).kind;
        kinds[kind as usize] += 1;
        fig.check(&Case::CapCap { r1, r2 }, &flat(&[p1, q1, p2, q2]), 1e-5);
    }
    fig.report("capsule–capsule, general");
    assert!(
        kinds[ClosestKind::Interior as usize] > 30 && kinds[ClosestKind::Clamped as usize] > 30,
        "{kinds:?}"
    );
}

#[test]
fn capsule_capsule_crossing() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut fig = Figures::default();
    for k in 0..200 {
        let p1 = rand_point(&mut rng);
        let u1 = rand_unit(&mut rng);
        let u2 = rand_unit(&mut rng);
        let (l1, l2) = (rng.random_range(0.05..0.6), rng.random_range(0.05..0.6));
        let (s0, t0) = (rng.random_range(0.05..0.95), rng.random_range(0.05..0.95));
        let n = unit(cross(&u1, &u2));
        // skeletons at 1e-4 .. 5e-2 m along their common normal; exactly touching for k % 10 == 0
        let gap = if k % 10 == 0 { 0.0 } else { 10f64.powf(rng.random_range(-4.0..-1.3)) };
        let x1 = add(&p1, s0 * l1, &u1);
        let x2 = add(&x1, gap, &n);
        let p2 = add(&x2, -t0 * l2, &u2);
        let (q1, q2) = (add(&p1, l1, &u1), add(&p2, l2, &u2));
        let cl = segment_segment_closest(&p1, &q1, &p2, &q2);
        assert_eq!(cl.kind, ClosestKind::Interior);
        assert_abs_diff_eq!(cl.s, s0, epsilon = 1e-9);
        assert_abs_diff_eq!(cl.t, t0, epsilon = 1e-9);
        assert_abs_diff_eq!(segment_segment_distance(&p1, &q1, &p2, &q2), gap, epsilon = 1e-14);
        let (r1, r2) = radii(&mut rng);
        let case = Case::CapCap { r1, r2 };
        let x = flat(&[p1, q1, p2, q2]);
        if gap == 0.0 {
            // a cone: the value is exact and the one-sided derivatives finite
            assert_abs_diff_eq!(case.eval(&x), case.brute(&x), epsilon = 1e-9);
            let g = dual_gradient(&case, &x);
            assert!(g.iter().all(|v| v.is_finite()) && g.iter().any(|v| *v != 0.0));
            assert!(hyper_hessian(&case, &x).iter().flatten().all(|v| v.is_finite()));
            // the squared skeleton distance is smooth there: zero gradient
            let x2d = |i: usize| -> Vec<Dual64> {
                (0..12).map(|k| Dual64::new(x[k], f64::from(u8::from(k == i)))).collect()
            };
            for i in 0..12 {
                let xd = x2d(i);
                let d2 = segment_segment_distance2(&v3(&xd, 0), &v3(&xd, 1), &v3(&xd, 2), &v3(&xd, 3));
                assert_abs_diff_eq!(d2.eps, 0.0, epsilon = 1e-15);
            }
        } else {
            fig.check(&case, &x, 1e-5 * gap.min(1.0) * 10.0);
        }
    }
    fig.report("capsule–capsule, crossing");
}

/// Near-parallel pairs at 1e-6 ..= 1e-3 rad: `shifted` ones (offset sideways and along the axis,
/// mostly clamped closest points) and `pivot` ones (the common perpendicular of the lines inside both
/// segments: interior closest points, at a gap `g` of the order of `θ·L`, where the Hessian grows
/// like `max(1, g/(θL))/(θL)`).
#[test]
fn capsule_capsule_near_parallel() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut shifted = Figures::default();
    let mut pivot = Figures::default();
    for k in 0..240 {
        let angle = 10f64.powf(rng.random_range(-6.0..=-3.0));
        let p1 = rand_point(&mut rng);
        let u1 = rand_unit(&mut rng);
        let w = rand_perp(&mut rng, &u1);
        let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let u2 = tilt(&[sign * u1[0], sign * u1[1], sign * u1[2]], &w, angle);
        let (l1, l2) = (rng.random_range(0.2..0.6), rng.random_range(0.2..0.6));
        let q1 = add(&p1, l1, &u1);
        let (r1, r2) = radii(&mut rng);
        let case = Case::CapCap { r1, r2 };
        if k % 2 == 0 {
            let off = rand_perp(&mut rng, &u1);
            let p2 = add(&add(&p1, rng.random_range(0.02..0.3), &off), rng.random_range(-0.8..0.8) * l1, &u1);
            let q2 = add(&p2, l2, &u2);
            // steps well below θ·L: a larger tilt would flip which end of the overlap is closest
            shifted.check(&case, &flat(&[p1, q1, p2, q2]), (1e-2 * angle * l1.min(l2)).min(1e-5));
        } else {
            let (s0, t0) = (rng.random_range(0.1..0.9), rng.random_range(0.1..0.9));
            let n = unit(cross(&u1, &u2));
            // gap g = θ·L·10^[−1, 1]: the Hessian grows like g/(θL)² (an out-of-plane tilt φ turns the
            // common normal by φ/θ), so finite differences need steps ≪ θL·min(1, θL/g)
            let tl = angle * l1.min(l2);
            let gap = (tl * 10f64.powf(rng.random_range(-1.0..1.0))).min(0.3);
            let x2 = add(&add(&p1, s0 * l1, &u1), gap, &n);
            let p2 = add(&x2, -t0 * l2, &u2);
            let q2 = add(&p2, l2, &u2);
            let cl = segment_segment_closest(&p1, &q1, &p2, &q2);
            assert_eq!(cl.kind, ClosestKind::Interior);
            // the construction itself places the crossing within ≈ ε/θ along the axis
            assert_abs_diff_eq!(cl.s, s0, epsilon = 1e-9 / angle);
            let scale = tl * (tl / gap).min(1.0);
            let steps = [3e-3, 1e-2, 3e-2, 1e-1].map(|k: f64| (k * scale).min(1e-5));
            pivot.check_steps(&case, &flat(&[p1, q1, p2, q2]), &steps);
        }
    }
    shifted.report("capsule–capsule, near-parallel, shifted");
    pivot.report("capsule–capsule, near-parallel, interior closest points");
}

/// Exactly parallel (same or opposite direction) and offset along the axis so that the projections do
/// not overlap: the closest points are two ends, unique, and the derivatives exist.
#[test]
fn capsule_capsule_exactly_parallel_offset_along_the_axis() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut fig = Figures::default();
    for _ in 0..100 {
        let p1 = rand_point(&mut rng);
        let u = [1.0, 0.0, 0.0];
        let (l1, l2) = (rng.random_range(0.1..0.5), rng.random_range(0.1..0.5));
        let q1 = add(&p1, l1, &u);
        let side = [0.0, rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)];
        let gap = rng.random_range(0.01..0.3);
        let (p2, q2) = if rng.random_bool(0.5) {
            let p2 = add(&add(&q1, gap, &u), 1.0, &side);
            (p2, add(&p2, l2, &u))
        } else {
            let q2 = add(&add(&p1, -gap, &u), 1.0, &side);
            (add(&q2, -l2, &u), q2)
        };
        let (p2, q2) = if rng.random_bool(0.5) { (q2, p2) } else { (p2, q2) };
        let cl = segment_segment_closest(&p1, &q1, &p2, &q2);
        assert_eq!(cl.kind, ClosestKind::Parallel);
        let (r1, r2) = radii(&mut rng);
        fig.check(&Case::CapCap { r1, r2 }, &flat(&[p1, q1, p2, q2]), 1e-5);
    }
    fig.report("capsule–capsule, exactly parallel, offset along the axis");
}

/// Values stay exact (≤ 1e-9 m) across the parallel threshold and for overlapping parallel segments,
/// where the distance is not differentiable; degenerate segments act as points.
#[test]
fn parallel_threshold_and_degenerate_values() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..60 {
        let p1 = rand_point(&mut rng);
        let u1 = rand_unit(&mut rng);
        let w = rand_perp(&mut rng, &u1);
        let angle = [0.0, 1e-14, 1e-13, 1e-12, 1e-11, 1e-9, 1e-7][rng.random_range(0..7)];
        let u2 = tilt(&u1, &w, angle);
        let q1 = add(&p1, 0.5, &u1);
        let p2 = add(
            &add(&p1, rng.random_range(-0.3..0.3), &u1),
            rng.random_range(0.0..0.2),
            &rand_perp(&mut rng, &u1),
        );
        let q2 = add(&p2, rng.random_range(0.1..0.6), &u2);
        let d = segment_segment_distance(&p1, &q1, &p2, &q2);
        assert_abs_diff_eq!(d, brute_segments(&p1, &q1, &p2, &q2), epsilon = 1e-9);
        let xd: Vec<Dual64> = flat(&[p1, q1, p2, q2]).iter().map(|&v| Dual64::new(v, 1.0)).collect();
        assert!(segment_segment_distance(&v3(&xd, 0), &v3(&xd, 1), &v3(&xd, 2), &v3(&xd, 3)).eps.is_finite());
        // a degenerate second segment is its first point
        let d = segment_segment_distance(&p1, &q1, &p2, &p2);
        assert_abs_diff_eq!(d, brute_point_segment(&p2, &p1, &q1), epsilon = 1e-12);
        assert_eq!(segment_segment_closest(&p2, &p2, &p1, &q1).kind, ClosestKind::Degenerate);
        assert_abs_diff_eq!(point_segment_distance2(&p2, &p1, &q1), d * d, epsilon = 1e-15);
    }
}

#[test]
fn sphere_capsule_foot_inside_and_clamped() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut figs = [Figures::default(), Figures::default(), Figures::default()];
    for k in 0..240 {
        let a = rand_point(&mut rng);
        let u = rand_unit(&mut rng);
        let l = rng.random_range(0.05..0.6);
        let b = add(&a, l, &u);
        let region = k % 3;
        let lambda = match region {
            0 => rng.random_range(0.05..0.95),
            1 => rng.random_range(-1.0..-0.05),
            _ => rng.random_range(1.05..2.0),
        };
        let c0 = add(&add(&a, lambda * l, &u), rng.random_range(0.01..0.3), &rand_perp(&mut rng, &u));
        let want = match region {
            0 => lambda,
            1 => 0.0,
            _ => 1.0,
        };
        assert_abs_diff_eq!(point_segment_closest(&c0, &a, &b), want, epsilon = 1e-12);
        let (rs, rc) = radii(&mut rng);
        figs[region].check(&Case::SphCap { rs, rc }, &flat(&[c0, a, b]), 1e-5);
    }
    figs[0].report("sphere–capsule, foot inside");
    figs[1].report("sphere–capsule, clamped at a");
    figs[2].report("sphere–capsule, clamped at b");
}

#[test]
fn sphere_sphere_derivatives_and_contact() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut fig = Figures::default();
    for _ in 0..100 {
        let (r1, r2) = radii(&mut rng);
        fig.check(&Case::SphSph { r1, r2 }, &flat(&[rand_point(&mut rng), rand_point(&mut rng)]), 1e-5);
    }
    fig.report("sphere–sphere");
    // coincident centres: finite value and derivatives (zero: a subgradient of the cone)
    let c = [Dual64::new(0.1, 1.0), Dual64::new(0.2, 0.0), Dual64::new(0.3, 0.0)];
    let d = sphere_sphere(&c, 0.1, &[Dual64::from(0.1), Dual64::from(0.2), Dual64::from(0.3)], 0.2);
    assert_abs_diff_eq!(d.re, -0.3, epsilon = 1e-15);
    assert_eq!(d.eps, 0.0);
}
