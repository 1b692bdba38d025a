//! Superquadric surface functions: signs, derivatives, quadric forms, closest point on a segment,
//! validation, margins and convexity.

use approx::assert_relative_eq;
use elude::avoidance::obstacle::{Pose, PoseParams, Superquadric};
use elude::scalar::{Dual64, HyperDual64};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Every form, with valid parameters, and points on its surface (obstacle frame).
fn shapes() -> Vec<(Superquadric, Vec<[f64; 3]>)> {
    use Superquadric::*;
    vec![
        (Ellipsoid { a: 0.5, b: 0.3, c: 0.8 }, vec![[0.5, 0.0, 0.0], [0.0, -0.3, 0.0], [0.0, 0.0, 0.8]]),
        (Sphere { r: 0.4 }, vec![[0.4, 0.0, 0.0], [0.0, 0.4 * 0.6, 0.4 * 0.8]]),
        (Even { a: 0.5, b: 0.3, c: 0.2, n: 3 }, vec![[0.5, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, -0.2]]),
        (Cylindrical { r: 0.3, h: 0.6, n: 4 }, vec![[0.3 * 0.6, 0.3 * 0.8, 0.0], [0.0, 0.0, 0.6]]),
        (
            General { a: 0.5, b: 0.3, c: 0.2, l: 1, m: 2, n: 3 },
            vec![[0.5, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.2]],
        ),
        (
            Trapezoid { a: 0.5, m: 0.4, d: 0.3, c: 0.2, n: 2 },
            // at x = 0 the half-width is d; the x intercept is a
            vec![[0.5, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.2]],
        ),
        (
            Pyramid { m1: -0.5, d1: 0.4, m2: 0.3, d2: 0.3, c: 0.5, n: 2 },
            vec![[0.4, 0.0, 0.0], [0.0, -0.3, 0.0], [0.0, 0.0, 0.5]],
        ),
        (
            Cone { m: -0.4, d: 0.3, c: 0.5, n: 3 },
            vec![[0.3, 0.0, 0.0], [0.3 * 0.6, 0.3 * 0.8, 0.0], [0.0, 0.0, -0.5]],
        ),
        (Ellipse { a: 0.5, b: 0.2 }, vec![[0.5, 0.0, 0.0], [0.0, 0.2, 3.0]]),
        (Circle { r: 0.4 }, vec![[0.4 * 0.6, -0.4 * 0.8, 0.0], [0.0, 0.4, -2.0]]),
        (SuperEllipse { a: 0.66, b: 0.4, n: 4 }, vec![[0.66, 0.0, 0.0], [0.0, -0.4, 1.0]]),
        (Trapezoid2d { a: 0.5, m: -0.3, d: 0.25, n: 1 }, vec![[-0.5, 0.0, 0.0], [0.0, 0.25, 0.0]]),
    ]
}

#[test]
fn every_variant_is_covered_and_valid() {
    let kinds: Vec<&str> = shapes().iter().map(|(s, _)| s.kind()).collect();
    assert_eq!(kinds.len(), 12);
    for (s, _) in shapes() {
        s.validate().unwrap();
        assert!(s.is_convex(), "{s:?}");
    }
}

#[test]
fn signs_inside_on_outside() {
    for (s, on) in shapes() {
        assert_relative_eq!(s.value(&[0.0; 3]), -1.0);
        for p in &on {
            let v = s.value(p);
            assert!(v.abs() < 1e-12, "{s:?} at {p:?}: {v}");
            // the shapes are star-shaped about the origin: inside below, outside above
            let inner = p.map(|x| 0.99 * x);
            let outer = p.map(|x| 1.01 * x);
            if s.is_planar() {
                let (inner, outer) = ([inner[0], inner[1], p[2]], [outer[0], outer[1], p[2]]);
                assert!(s.value(&inner) < 0.0, "{s:?} at {inner:?}");
                assert!(s.value(&outer) > 0.0, "{s:?} at {outer:?}");
            } else {
                assert!(s.value(&inner) < 0.0, "{s:?} at {inner:?}");
                assert!(s.value(&outer) > 0.0, "{s:?} at {outer:?}");
            }
        }
        // far away
        let far = [3.0, -2.5, if s.is_planar() { 100.0 } else { 2.0 }];
        assert!(s.value(&far) > 0.0, "{s:?}");
    }
}

#[test]
fn planar_forms_ignore_z() {
    for (s, _) in shapes().into_iter().filter(|(s, _)| s.is_planar()) {
        for z in [-5.0, 0.3, 7.0] {
            assert_eq!(s.value(&[0.21, -0.13, z]), s.value(&[0.21, -0.13, 0.0]));
        }
    }
}

#[test]
fn paper_rectangle_is_eq_58() {
    // eq. 58 with semi-axes inflated by d_s = 0.2: h = 1 − (x/0.66)⁸ − (y/0.4)⁸
    let s = Superquadric::SuperEllipse { a: 0.46, b: 0.2, n: 4 }.inflated(0.2).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(58);
    for _ in 0..100 {
        let x: [f64; 3] = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0];
        let h = 1.0 - (x[0] / 0.66).powi(8) - (x[1] / 0.4).powi(8);
        assert_relative_eq!(-s.value(&x), h, max_relative = 1e-14, epsilon = 1e-14);
    }
}

fn random_point(rng: &mut ChaCha8Rng, s: &Superquadric) -> [f64; 3] {
    let e = s.half_extents();
    let ez = if e[2].is_finite() { e[2] } else { 1.0 };
    // within 1.3 × the extent in x and z: the tapers of `shapes()` stay positive there
    [rng.random_range(-1.3..1.3) * e[0], rng.random_range(-1.5..1.5) * e[1], rng.random_range(-1.3..1.3) * ez]
}

/// Gradient and Hessian of `S` by one hyper-dual pass per pair `(i, j)`.
fn ad_derivatives(s: &Superquadric, x: &[f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut g = [0.0; 3];
    let mut h = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let xd: [HyperDual64; 3] = std::array::from_fn(|k| {
                HyperDual64::new(x[k], f64::from(u8::from(k == i)), f64::from(u8::from(k == j)), 0.0)
            });
            let v = s.surface(&xd);
            assert_relative_eq!(v.re, s.value(x), max_relative = 1e-13);
            g[i] = v.eps1;
            h[i][j] = v.eps1eps2;
        }
    }
    (g, h)
}

/// Gradient by forward mode (used inside the finite-difference Hessian).
fn dual_gradient(s: &Superquadric, x: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| {
        let xd: [Dual64; 3] = std::array::from_fn(|k| Dual64::new(x[k], f64::from(u8::from(k == i))));
        s.surface(&xd).eps
    })
}

fn close(a: f64, b: f64, scale: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(scale)
}

#[test]
fn gradient_and_hessian_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (s, _) in shapes() {
        for _ in 0..40 {
            let x = random_point(&mut rng, &s);
            let (g, h) = ad_derivatives(&s, &x);
            let step = 1e-5 * s.half_extents()[0];
            let gscale = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..3 {
                let mut xp = x;
                let mut xm = x;
                xp[i] += step;
                xm[i] -= step;
                let fd = (s.value(&xp) - s.value(&xm)) / (2.0 * step);
                assert!(close(g[i], fd, gscale, 1e-6), "{s:?} at {x:?}: dS/dx{i} = {} vs fd {fd}", g[i]);
                let gp = dual_gradient(&s, &xp);
                let gm = dual_gradient(&s, &xm);
                let hscale = h.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                for j in 0..3 {
                    let fd = (gp[j] - gm[j]) / (2.0 * step);
                    assert!(
                        close(h[j][i], fd, hscale, 1e-6),
                        "{s:?} at {x:?}: H{j}{i} = {} vs {fd}",
                        h[j][i]
                    );
                }
            }
            // symmetric
            for i in 0..3 {
                for j in 0..3 {
                    assert_relative_eq!(h[i][j], h[j][i], max_relative = 1e-12, epsilon = 1e-12);
                }
            }
        }
    }
}

fn quadric_shapes() -> Vec<Superquadric> {
    vec![
        Superquadric::Ellipsoid { a: 0.5, b: 0.3, c: 0.8 },
        Superquadric::Sphere { r: 0.4 },
        Superquadric::Ellipse { a: 0.5, b: 0.2 },
        Superquadric::Circle { r: 0.4 },
    ]
}

fn random_pose(rng: &mut ChaCha8Rng) -> Pose {
    Pose::from_params(&PoseParams {
        xyz: std::array::from_fn(|_| rng.random_range(-2.0..2.0)),
        rpy: std::array::from_fn(|_| rng.random_range(-3.0..3.0)),
    })
}

#[test]
fn quadric_form_equals_surface_before_and_after_transform() {
    let mut rng = ChaCha8Rng::seed_from_u64(39);
    for s in quadric_shapes() {
        let q = s.quadric().unwrap();
        for _ in 0..50 {
            let x: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
            assert_relative_eq!(q.value(&x), s.value(&x), max_relative = 1e-12, epsilon = 1e-12);
            let pose = random_pose(&mut rng);
            let qb = q.transformed(&pose.rotation, &pose.translation);
            let xb: [f64; 3] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            assert_relative_eq!(
                qb.value(&xb),
                s.value(&pose.to_local(&xb)),
                max_relative = 1e-12,
                epsilon = 1e-11
            );
            // the transformed Q stays symmetric
            for i in 0..3 {
                for j in 0..3 {
                    assert_relative_eq!(qb.q[i][j], qb.q[j][i], epsilon = 1e-12);
                }
            }
        }
    }
    for s in [
        Superquadric::Even { a: 1.0, b: 1.0, c: 1.0, n: 2 },
        Superquadric::SuperEllipse { a: 1.0, b: 1.0, n: 4 },
    ] {
        assert!(s.quadric().is_none());
    }
}

/// The minimiser of `V(λ) = S(M₁ + λU)` on `[0, 1]` by a dense search, then bisection on the sign of
/// `V'` (forward mode) in the bracketing cell — value comparisons alone (golden section) cannot resolve
/// an interior minimiser below about √ε.
fn dense_min(q: &elude::avoidance::obstacle::Quadric, m1: &[f64; 3], m2: &[f64; 3]) -> (f64, f64) {
    let at = |l: f64| -> f64 { q.value(&std::array::from_fn(|i| m1[i] + l * (m2[i] - m1[i]))) };
    let slope = |l: f64| -> f64 {
        let ld = Dual64::new(l, 1.0);
        q.value(&std::array::from_fn(|i| ld * (m2[i] - m1[i]) + m1[i])).eps
    };
    let n = 10_000;
    let (mut best, mut vbest) = (0usize, f64::INFINITY);
    for k in 0..=n {
        let v = at(k as f64 / n as f64);
        if v < vbest {
            best = k;
            vbest = v;
        }
    }
    let (mut lo, mut hi) = (best.saturating_sub(1) as f64 / n as f64, (best + 1).min(n) as f64 / n as f64);
    if slope(lo) >= 0.0 {
        return (lo, at(lo)); // increasing from the start of the cell: the minimum is its left end
    }
    if slope(hi) <= 0.0 {
        return (hi, at(hi));
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if slope(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let l = 0.5 * (lo + hi);
    (l, at(l))
}

#[test]
fn closest_on_segment_matches_dense_search() {
    let mut rng = ChaCha8Rng::seed_from_u64(44);
    let mut interior = 0;
    for s in quadric_shapes() {
        for _ in 0..100 {
            let pose = random_pose(&mut rng);
            let q = s.quadric().unwrap().transformed(&pose.rotation, &pose.translation);
            let m1: [f64; 3] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let m2: [f64; 3] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let (l, v) = q.closest_on_segment(&m1, &m2);
            let (ld, vd) = dense_min(&q, &m1, &m2);
            assert!((l - ld).abs() < 1e-9, "{s:?}: λ = {l} vs dense {ld}");
            assert!((v - vd).abs() < 1e-9 * vd.abs().max(1.0), "{s:?}: V = {v} vs dense {vd}");
            assert!((0.0..=1.0).contains(&l));
            if l > 0.0 && l < 1.0 {
                interior += 1;
            }
        }
    }
    assert!(interior > 50, "too few interior minima exercised: {interior}");
}

#[test]
fn closest_on_segment_degenerate_cases() {
    let q = Superquadric::Ellipsoid { a: 0.5, b: 0.3, c: 0.8 }.quadric().unwrap();
    let m = [0.7, -0.2, 0.1];
    let (l, v) = q.closest_on_segment(&m, &m);
    assert_eq!(l, 0.0);
    assert_relative_eq!(v, q.value(&m));
    // a link along the axis of a planar quadric: V is constant, λ = 0
    let q = Superquadric::Circle { r: 0.4 }.quadric().unwrap();
    let (l, v) = q.closest_on_segment(&[1.0, 0.5, 0.0], &[1.0, 0.5, 2.0]);
    assert_eq!(l, 0.0);
    assert_relative_eq!(v, (1.25 / 0.16) - 1.0, max_relative = 1e-14);
    // clamping at both ends
    let (l, _) = q.closest_on_segment(&[1.0, 0.0, 0.0], &[2.0, 0.0, 0.0]);
    assert_eq!(l, 0.0);
    let (l, _) = q.closest_on_segment(&[2.0, 0.0, 0.0], &[1.0, 0.0, 0.0]);
    assert_eq!(l, 1.0);
    // interior: the chord y = 1 of the circle, closest at x = 0
    let (l, v) = q.closest_on_segment(&[-1.0, 1.0, 0.0], &[3.0, 1.0, 0.0]);
    assert_relative_eq!(l, 0.25, max_relative = 1e-14);
    assert_relative_eq!(v, 1.0 / 0.16 - 1.0, max_relative = 1e-14);
}

#[test]
fn closest_on_segment_differentiates_like_the_envelope() {
    // dV(λ_m)/dM₁ = (1 − λ_m) ∇S(X_m) for an interior minimiser (envelope theorem), and the second
    // derivative through λ_m matches finite differences of the first.
    let q = Superquadric::Ellipsoid { a: 0.5, b: 0.3, c: 0.8 }
        .quadric()
        .unwrap()
        .transformed(&Pose::planar(0.3, -0.2, 0.4).rotation, &[0.3, -0.2, 0.1]);
    let m1 = [-1.0, 0.4, 0.2];
    let m2 = [1.5, 0.1, -0.3];
    let (l, _) = q.closest_on_segment(&m1, &m2);
    assert!(l > 0.0 && l < 1.0);
    for i in 0..3 {
        for j in 0..3 {
            let md: [HyperDual64; 3] = std::array::from_fn(|k| {
                HyperDual64::new(m1[k], f64::from(u8::from(k == i)), f64::from(u8::from(k == j)), 0.0)
            });
            let m2d = m2.map(HyperDual64::from);
            let (_, v) = q.closest_on_segment(&md, &m2d);
            let h = 1e-6;
            let grad_at = |dj: f64| {
                let mut p = m1;
                p[j] += dj;
                let pd: [Dual64; 3] = std::array::from_fn(|k| Dual64::new(p[k], f64::from(u8::from(k == i))));
                q.closest_on_segment(&pd, &m2.map(Dual64::from)).1.eps
            };
            let fd2 = (grad_at(h) - grad_at(-h)) / (2.0 * h);
            assert_relative_eq!(v.eps1eps2, fd2, max_relative = 1e-6, epsilon = 1e-7);
            // first derivative: envelope
            let x: [f64; 3] = std::array::from_fn(|k| m1[k] + l * (m2[k] - m1[k]));
            let xd: [Dual64; 3] = std::array::from_fn(|k| Dual64::new(x[k], f64::from(u8::from(k == i))));
            let grad_s = q.value(&xd).eps;
            assert_relative_eq!(v.eps1, (1.0 - l) * grad_s, max_relative = 1e-12, epsilon = 1e-12);
        }
    }
}

fn assert_rejected(s: Superquadric, field: &str) {
    match s.validate() {
        Err(elude::Error::Parameter { name, .. }) => {
            assert!(name.ends_with(field), "{s:?}: error names {name}, expected …{field}")
        }
        other => panic!("{s:?}: expected a parameter error on {field}, got {other:?}"),
    }
    assert!(!s.is_convex());
}

#[test]
fn validation_rejects_bad_parameters() {
    use Superquadric::*;
    assert_rejected(Ellipsoid { a: 0.0, b: 1.0, c: 1.0 }, "a");
    assert_rejected(Ellipsoid { a: 1.0, b: -1.0, c: 1.0 }, "b");
    assert_rejected(Ellipsoid { a: 1.0, b: 1.0, c: f64::NAN }, "c");
    assert_rejected(Sphere { r: -0.1 }, "r");
    assert_rejected(Circle { r: f64::INFINITY }, "r");
    assert_rejected(Even { a: 1.0, b: 1.0, c: 1.0, n: 0 }, "n");
    assert_rejected(
        Even { a: 1.0, b: 1.0, c: 1.0, n: elude::avoidance::obstacle::superquadric::MAX_EXPONENT_N + 1 },
        "n",
    );
    assert_rejected(Cylindrical { r: 1.0, h: 0.0, n: 1 }, "h");
    assert_rejected(General { a: 1.0, b: 1.0, c: 1.0, l: 1, m: 0, n: 1 }, "m");
    assert_rejected(SuperEllipse { a: 1.0, b: 1.0, n: 0 }, "n");
    assert_rejected(Ellipse { a: 1.0, b: 0.0 }, "b");
    // tapers that vanish inside the extent
    assert_rejected(Trapezoid { a: 1.0, m: 0.5, d: 0.5, c: 1.0, n: 1 }, "d");
    assert_rejected(Trapezoid { a: 1.0, m: -0.6, d: 0.5, c: 1.0, n: 1 }, "d");
    assert_rejected(Trapezoid { a: 1.0, m: f64::NAN, d: 0.5, c: 1.0, n: 1 }, "m");
    assert_rejected(Trapezoid2d { a: 1.0, m: 2.0, d: 1.0, n: 1 }, "d");
    assert_rejected(Pyramid { m1: 0.1, d1: 0.3, m2: 1.0, d2: 0.3, c: 0.5, n: 1 }, "d2");
    assert_rejected(Pyramid { m1: -1.0, d1: 0.3, m2: 0.0, d2: 0.3, c: 0.5, n: 1 }, "d1");
    assert_rejected(Cone { m: 1.0, d: 0.5, c: 0.5, n: 1 }, "d");
    assert_rejected(Cone { m: 0.0, d: 0.0, c: 0.5, n: 1 }, "d");
    // the message states the condition
    let e = Trapezoid { a: 1.0, m: 0.5, d: 0.5, c: 1.0, n: 1 }.validate().unwrap_err().to_string();
    assert!(e.contains("trapezoid.d") && e.contains("positive"), "{e}");
}

#[test]
fn inflation() {
    let mut rng = ChaCha8Rng::seed_from_u64(37);
    let ds = 0.2;
    // circle and sphere: exactly the offset surface
    let c = Superquadric::Circle { r: 0.4 };
    let ci = c.inflated(ds).unwrap();
    let s = Superquadric::Sphere { r: 0.4 };
    let si = s.inflated(ds).unwrap();
    for _ in 0..100 {
        let t: f64 = rng.random_range(-3.2..3.2);
        let p = [(0.4 + ds) * t.cos(), (0.4 + ds) * t.sin(), rng.random_range(-1.0..1.0)];
        assert!(ci.value(&p).abs() < 1e-14);
        let u: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let nu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let p = u.map(|x| x / nu * (0.4 + ds));
        assert!(si.value(&p).abs() < 1e-14);
    }
    // ellipse: ds apart at the axis intercepts …
    let e = Superquadric::Ellipse { a: 2.0, b: 1.0 };
    let ei = e.inflated(1.0).unwrap();
    assert!(ei.value(&[3.0, 0.0, 0.0]).abs() < 1e-15);
    assert!(ei.value(&[0.0, 2.0, 0.0]).abs() < 1e-15);
    // … but only approximately elsewhere: at 45° the offset point sticks out (documented)
    let t = std::f64::consts::FRAC_PI_4;
    let nrm = (1.0f64 * t.cos()).hypot(2.0 * t.sin());
    let off = [t.cos() * (2.0 + 1.0 / nrm), t.sin() * (1.0 + 2.0 / nrm), 0.0];
    assert!(ei.value(&off) > 0.0);
    // rectangle (eq. 58): a point at distance ds from the rectangle's side sticks out (documented),
    // and the rectangle's corner sticks out of the uninflated superquadric
    let r0 = Superquadric::SuperEllipse { a: 0.46, b: 0.2, n: 4 };
    let r = r0.inflated(0.2).unwrap();
    assert_eq!(r, Superquadric::SuperEllipse { a: 0.66, b: 0.4, n: 4 });
    assert!(r.value(&[0.66, 0.2, 0.0]) > 0.0);
    assert!(r0.value(&[0.46, 0.2, 0.0]) > 0.0);
    assert!(r.value(&[0.46, 0.2, 0.0]) < 0.0);
    // tapers: d grows, slopes kept
    assert_eq!(
        Superquadric::Cone { m: 0.2, d: 0.3, c: 0.5, n: 1 }.inflated(0.1).unwrap(),
        Superquadric::Cone { m: 0.2, d: 0.4, c: 0.6, n: 1 }
    );
    assert!(c.inflated(-0.1).is_err());
    assert!(c.inflated(f64::NAN).is_err());
    assert_eq!(c.inflated(0.0).unwrap(), c);
}

/// Second differences of a half-width profile on a fine grid: the largest (> 0 means not concave).
fn max_second_difference(g: impl Fn(f64) -> f64) -> f64 {
    let n = 4000;
    let h = 2.0 / n as f64;
    (1..n)
        .map(|k| {
            let s = -1.0 + k as f64 * h;
            g(s - h) - 2.0 * g(s) + g(s + h)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn convexity_conditions_match_the_half_width_profiles() {
    for n in [1u32, 2, 4] {
        let p = f64::from(2 * n);
        let kstar = (p - 1.0) * 2f64.powf(1.0 / p) / p;
        for (factor, convex) in [(0.97, true), (1.03, false)] {
            // planar trapezoid: half-width (m x + d)(1 − (x/a)^p)^{1/p}, a = d = 1
            let m = factor * kstar;
            let s = Superquadric::Trapezoid2d { a: 1.0, m, d: 1.0, n };
            assert_eq!(s.is_convex(), convex, "{s:?}");
            let g = |x: f64| (m * x + 1.0) * (1.0 - x.powi(2 * n as i32)).max(0.0).powf(1.0 / p);
            assert_eq!(max_second_difference(g) <= 1e-12, convex, "{s:?}");
            let t3 = Superquadric::Trapezoid { a: 1.0, m, d: 1.0, c: 1.0, n };
            assert_eq!(t3.is_convex(), convex);
            let py = Superquadric::Pyramid { m1: m, d1: 1.0, m2: m, d2: 1.0, c: 1.0, n };
            assert_eq!(py.is_convex(), convex);
        }
        // cone: radius (m z + d)(1 − (z/c)^p)^{1/2}; find the threshold by bisection on the profile
        let concave = |m: f64| {
            max_second_difference(|z: f64| (m * z + 1.0) * (1.0 - z.powi(2 * n as i32)).max(0.0).sqrt())
                <= 1e-12
        };
        let (mut lo, mut hi) = (0.0, 0.999);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if concave(mid) { lo = mid } else { hi = mid }
        }
        for (m, expect) in [(0.97 * lo, true), (1.03 * lo, false)] {
            let s = Superquadric::Cone { m, d: 1.0, c: 1.0, n };
            assert_eq!(s.is_convex(), expect, "{s:?}, profile threshold {lo}");
        }
    }
}

#[test]
fn scenario_syntax() {
    let s: Superquadric = toml::from_str("kind = \"super_ellipse\"\na = 0.66\nb = 0.4\nn = 4").unwrap();
    assert_eq!(s, Superquadric::SuperEllipse { a: 0.66, b: 0.4, n: 4 });
    let s: Superquadric = toml::from_str("kind = \"trapezoid2d\"\na = 1.0\nm = 0.1\nd = 0.5\nn = 1").unwrap();
    assert_eq!(s.kind(), "trapezoid2d");
    assert!(toml::from_str::<Superquadric>("kind = \"circle\"\nr = 0.4\nextra = 1").is_err());
    assert!(toml::from_str::<Superquadric>("kind = \"blob\"\nr = 0.4").is_err());
    for (s, _) in shapes() {
        let text = toml::to_string(&s).unwrap();
        assert_eq!(toml::from_str::<Superquadric>(&text).unwrap(), s);
    }
}

/// The even powers of the surface functions (repeated squaring inside `surface`) agree with
/// `f64::powi` for every exponent and many seeded points, and their dual parts with the analytic
/// derivative `2n·u^{2n−1}/a`.
#[test]
fn even_powers_match_powi_and_their_derivative() {
    let mut rng = ChaCha8Rng::seed_from_u64(64);
    let mut next = || rng.random_range(-1.2..1.2);
    for n in 1..=64u32 {
        let (a, b, c) = (0.7, 0.5, 0.3);
        let shape = Superquadric::Even { a, b, c, n };
        for _ in 0..50 {
            let x = [next(), next(), next()];
            let p = 2 * n as i32;
            let want = (x[0] / a).powi(p) + (x[1] / b).powi(p) + (x[2] / c).powi(p) - 1.0;
            let got = shape.value(&x);
            assert!((got - want).abs() <= 1e-13 * want.abs().max(1.0), "n = {n}: {got} vs {want}");
            let xd = [Dual64::new(x[0], 1.0), Dual64::from(x[1]), Dual64::from(x[2])];
            let d = shape.surface(&xd).eps;
            let dwant = f64::from(p) * (x[0] / a).powi(p - 1) / a;
            assert!((d - dwant).abs() <= 1e-12 * dwant.abs().max(1.0), "n = {n}: d {d} vs {dwant}");
        }
    }
}
