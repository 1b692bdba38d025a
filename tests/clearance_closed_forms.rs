//! `elude::avoidance::clearance` against closed forms computed independently here.

use approx::assert_abs_diff_eq;
use elude::avoidance::clearance::{
    Capsule, ExactShape, Placement, TrueShape, min_clearance, signed_distance,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V) -> f64 {
    dot(a, a).sqrt()
}
fn lerp(a: V, b: V, s: f64) -> V {
    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
}

/// Distance from `p` to the segment `a`–`b`.
fn point_segment(p: V, a: V, b: V) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let s = if l2 > 0.0 { (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    norm(sub(p, lerp(a, b, s)))
}

/// `p_base = R·p_local + t`.
fn apply(pl: &Placement, p: V) -> V {
    let r = &pl.rotation;
    [dot(r[0], p) + pl.translation[0], dot(r[1], p) + pl.translation[1], dot(r[2], p) + pl.translation[2]]
}

/// A uniformly random rotation (unit quaternion → matrix) and translation.
fn random_placement(rng: &mut ChaCha8Rng) -> Placement {
    let mut q = [0.0; 4];
    loop {
        for v in q.iter_mut() {
            *v = rng.random_range(-1.0..1.0);
        }
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n > 0.1 && n < 1.0 {
            q.iter_mut().for_each(|v| *v /= n);
            break;
        }
    }
    let [w, x, y, z] = q;
    let rotation = [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ];
    let translation = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
    Placement { rotation, translation }
}

fn random_point(rng: &mut ChaCha8Rng, half: f64) -> V {
    [rng.random_range(-half..half), rng.random_range(-half..half), rng.random_range(-half..half)]
}

/// A capsule given in shape-local coordinates, expressed in base coordinates.
fn capsule_in(pl: &Placement, a: V, b: V, radius: f64) -> Capsule {
    Capsule { a: apply(pl, a), b: apply(pl, b), radius }
}

/// Analytic distance from `p` to the axis-aligned box of half extents `h` (0 inside).
fn point_box(p: V, h: V) -> f64 {
    let q = [(p[0].abs() - h[0]).max(0.0), (p[1].abs() - h[1]).max(0.0), (p[2].abs() - h[2]).max(0.0)];
    norm(q)
}

/// Distance from the segment `a`–`b` to an axis-aligned box: `s ↦ point_box(a + s(b − a))` is convex,
/// so ternary search on values alone converges to its minimum; after 200 steps the bracket is below
/// 1e-30 of the segment, so the value is exact to rounding (1-Lipschitz in the point).
fn segment_box(a: V, b: V, h: V) -> f64 {
    let f = |s: f64| point_box(lerp(a, b, s), h);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..200 {
        let m1 = lo + (hi - lo) / 3.0;
        let m2 = hi - (hi - lo) / 3.0;
        if f(m1) <= f(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
}

#[test]
fn capsule_vs_ball_is_point_segment_distance_minus_radii() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut penetrating = 0;
    for _ in 0..500 {
        let rb = rng.random_range(0.05..1.0);
        let rc = rng.random_range(0.0..0.3);
        let pl = random_placement(&mut rng);
        let cap = Capsule { a: random_point(&mut rng, 3.0), b: random_point(&mut rng, 3.0), radius: rc };
        let expected = point_segment(pl.translation, cap.a, cap.b) - rb - rc;
        let got = signed_distance(&TrueShape::Ball { radius: rb }, &pl, &cap);
        assert_abs_diff_eq!(got, expected, epsilon = 1e-9);
        penetrating += usize::from(expected < 0.0);
    }
    assert!(penetrating > 10, "only {penetrating} penetrating cases");
    // A degenerate capsule is a ball.
    let cap = Capsule { a: [1.0, 2.0, 2.0], b: [1.0, 2.0, 2.0], radius: 0.5 };
    let d = signed_distance(&TrueShape::Ball { radius: 1.0 }, &Placement::identity(), &cap);
    assert_abs_diff_eq!(d, 1.5, epsilon = 1e-12);
}

#[test]
fn planar_capsule_vs_circle_matches_closed_form_including_penetration() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..1000 {
        let r0 = rng.random_range(0.1..0.8);
        let rc = rng.random_range(0.0..0.2);
        let (cx, cy, ang) =
            (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-3.2..3.2));
        let pl = Placement::planar(cx, cy, ang);
        let a = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0), 0.0];
        let b = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0), 0.0];
        let cap = Capsule { a, b, radius: rc };
        // Penetrating: minus the depth, r_sum − d (the configuration obstacle is a stadium).
        let expected = point_segment([cx, cy, 0.0], a, b) - r0 - rc;
        let shape = ExactShape::new(&TrueShape::circle(r0)).unwrap();
        let got = shape.signed_distance(&pl, &cap);
        assert_abs_diff_eq!(got, expected, epsilon = 1e-9);
        if expected < 0.0 { inside += 1 } else { outside += 1 }
    }
    assert!(inside > 50 && outside > 50, "{inside} penetrating, {outside} apart");
}

#[test]
fn planar_capsule_vs_rectangle_matches_segment_box_distance() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let rect = TrueShape::rectangle(0.46, 0.2);
    let shape = ExactShape::new(&rect).unwrap();
    let h = [0.46, 0.2, 10.0];
    let mut n = 0;
    while n < 500 {
        let pl = Placement::planar(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-3.2..3.2),
        );
        // Local endpoints, mapped to base by the placement (which keeps z = 0).
        let la = [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5), 0.0];
        let lb = [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5), 0.0];
        let expected = segment_box(la, lb, h);
        // The search converges onto the edge of a zero plateau, so a crossing segment reads as a
        // rounding-level positive value: skip those (penetration is tested separately).
        if expected < 1e-9 {
            continue;
        }
        let rc = rng.random_range(0.0..0.2);
        let cap = capsule_in(&pl, la, lb, rc);
        assert_abs_diff_eq!(shape.signed_distance(&pl, &cap), expected - rc, epsilon = 1e-9);
        n += 1;
    }
}

#[test]
fn rotated_cuboid_matches_segment_box_distance() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut n = 0;
    while n < 500 {
        let h = [rng.random_range(0.1..1.0), rng.random_range(0.1..1.0), rng.random_range(0.1..1.0)];
        let pl = random_placement(&mut rng);
        let (la, lb) = (random_point(&mut rng, 2.5), random_point(&mut rng, 2.5));
        let expected = segment_box(la, lb, h);
        // The search converges onto the edge of a zero plateau, so a crossing segment reads as a
        // rounding-level positive value: skip those (penetration is tested separately).
        if expected < 1e-9 {
            continue;
        }
        let rc = rng.random_range(0.0..0.2);
        let got = signed_distance(&TrueShape::Cuboid { half_extents: h }, &pl, &capsule_in(&pl, la, lb, rc));
        assert_abs_diff_eq!(got, expected - rc, epsilon = 1e-9);
        n += 1;
    }
}

#[test]
fn penetration_depth_of_axis_parallel_segment_in_rotated_cuboid() {
    // A segment along local x whose depth is known: the shortest way out is along one of the six face
    // normals (the edge × segment directions coincide with face normals here).
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for _ in 0..300 {
        let h = [rng.random_range(0.2..1.0), rng.random_range(0.2..1.0), rng.random_range(0.2..1.0)];
        let pl = random_placement(&mut rng);
        let y0 = rng.random_range(-0.95..0.95) * h[1];
        let z0 = rng.random_range(-0.95..0.95) * h[2];
        let x1: f64 = rng.random_range(-2.0..2.0) * h[0];
        let x2: f64 = rng.random_range(-2.0..2.0) * h[0];
        let (xmin, xmax) = (x1.min(x2), x1.max(x2));
        if xmax < -h[0] || xmin > h[0] {
            continue;
        }
        let depth = [h[0] - xmin, h[0] + xmax, h[1] - y0, h[1] + y0, h[2] - z0, h[2] + z0]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let rc = rng.random_range(0.0..0.2);
        let cap = capsule_in(&pl, [x1, y0, z0], [x2, y0, z0], rc);
        let got = signed_distance(&TrueShape::Cuboid { half_extents: h }, &pl, &cap);
        assert_abs_diff_eq!(got, -depth - rc, epsilon = 1e-9);
    }
    // The planar rectangle crossed by a segment: depth = distance to the nearer short side.
    let rect = ExactShape::new(&TrueShape::rectangle(0.46, 0.2)).unwrap();
    for k in 0..20 {
        let pl = Placement::planar(1.0, 1.4, 0.3 * k as f64);
        let x0 = -0.4 + 0.04 * k as f64;
        let cap = capsule_in(&pl, [x0, -1.0, 0.0], [x0, 1.0, 0.0], 0.05);
        assert_abs_diff_eq!(rect.signed_distance(&pl, &cap), -(0.46 - x0.abs()) - 0.05, epsilon = 1e-9);
    }
}

#[test]
fn cylinder_simple_cases() {
    let (r, hh) = (0.5, 0.8);
    let shape = ExactShape::new(&TrueShape::Cylinder { radius: r, half_height: hh }).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for _ in 0..100 {
        let pl = random_placement(&mut rng);
        let rc = rng.random_range(0.0..0.1);
        let phi: f64 = rng.random_range(-3.2..3.2);
        let (c, s) = (phi.cos(), phi.sin());
        // Above the cap, over the disc: z − h.
        let z = rng.random_range(1.0..2.0);
        let p = [0.3 * c, 0.3 * s, z];
        assert_abs_diff_eq!(
            shape.signed_distance(&pl, &capsule_in(&pl, p, p, rc)),
            z - hh - rc,
            epsilon = 1e-9
        );
        // A segment parallel to the axis, beside it: ρ − R.
        let rho = rng.random_range(0.6..2.0);
        let cap = capsule_in(&pl, [rho * c, rho * s, -0.5], [rho * c, rho * s, 0.7], rc);
        assert_abs_diff_eq!(shape.signed_distance(&pl, &cap), rho - r - rc, epsilon = 1e-9);
        // Diagonally beyond the rim: distance to the rim circle.
        let p = [rho * c, rho * s, z];
        let expected = (rho - r).hypot(z - hh) - rc;
        assert_abs_diff_eq!(shape.signed_distance(&pl, &capsule_in(&pl, p, p, rc)), expected, epsilon = 1e-9);
        // Inside, parallel to the axis and near the side: depth R − ρ.
        let rho = rng.random_range(0.3..0.5);
        let cap = capsule_in(&pl, [rho * c, rho * s, -0.4], [rho * c, rho * s, 0.4], rc);
        assert_abs_diff_eq!(shape.signed_distance(&pl, &cap), -(r - rho) - rc, epsilon = 1e-9);
        // Inside, a chord ⊥ axis near the top cap: depth h − z.
        let z = rng.random_range(0.7..0.79);
        let cap = capsule_in(&pl, [-0.6 * c, -0.6 * s, z], [0.6 * c, 0.6 * s, z], rc);
        assert_abs_diff_eq!(shape.signed_distance(&pl, &cap), -(hh - z) - rc, epsilon = 1e-9);
    }
}

#[test]
fn cone_simple_cases() {
    let (r, hh) = (0.6, 0.5);
    let shape = ExactShape::new(&TrueShape::Cone { radius: r, half_height: hh }).unwrap();
    let l = r.hypot(2.0 * hh);
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..100 {
        let pl = random_placement(&mut rng);
        let rc = rng.random_range(0.0..0.1);
        let phi: f64 = rng.random_range(-3.2..3.2);
        let (c, s) = (phi.cos(), phi.sin());
        // Above the apex, on the axis (inside the apex's normal cone): z − h.
        let z = rng.random_range(0.6..2.0);
        let p = [0.0, 0.0, z];
        assert_abs_diff_eq!(
            shape.signed_distance(&pl, &capsule_in(&pl, p, p, rc)),
            z - hh - rc,
            epsilon = 1e-9
        );
        // Below the base, over the disc: −h − z.
        let z = rng.random_range(-2.0..-0.6);
        let p = [0.2 * c, 0.2 * s, z];
        assert_abs_diff_eq!(
            shape.signed_distance(&pl, &capsule_in(&pl, p, p, rc)),
            -hh - z - rc,
            epsilon = 1e-9
        );
        // Off the lateral side: offset by `d` along the outward side normal from the generator midpoint.
        let d = rng.random_range(0.05..1.0);
        let (nr, nz) = (2.0 * hh / l, r / l);
        let (mr, mz) = (0.5 * r + d * nr, d * nz);
        let p = [mr * c, mr * s, mz];
        assert_abs_diff_eq!(shape.signed_distance(&pl, &capsule_in(&pl, p, p, rc)), d - rc, epsilon = 1e-9);
        // Inside, on the axis: depth min(z + h, (h − z)·R/L).
        let z = rng.random_range(-0.45..0.45);
        let p = [0.0, 0.0, z];
        let depth = (z + hh).min((hh - z) * r / l);
        assert_abs_diff_eq!(
            shape.signed_distance(&pl, &capsule_in(&pl, p, p, rc)),
            -depth - rc,
            epsilon = 1e-9
        );
    }
}

#[test]
fn cube_polyhedron_equals_cuboid() {
    let h = [0.3, 0.5, 0.7];
    let mut pts = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                pts.push([sx * h[0], sy * h[1], sz * h[2]]);
            }
        }
    }
    // An interior point must not change the hull.
    pts.push([0.1, -0.1, 0.2]);
    let poly = ExactShape::new(&TrueShape::ConvexPolyhedron { points: pts }).unwrap();
    let cube = ExactShape::new(&TrueShape::Cuboid { half_extents: h }).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let mut penetrating = 0;
    for _ in 0..500 {
        let pl = random_placement(&mut rng);
        let cap = capsule_in(
            &pl,
            random_point(&mut rng, 1.5),
            random_point(&mut rng, 1.5),
            rng.random_range(0.0..0.2),
        );
        let (dp, dc) = (poly.signed_distance(&pl, &cap), cube.signed_distance(&pl, &cap));
        assert_abs_diff_eq!(dp, dc, epsilon = 1e-9);
        penetrating += usize::from(dc < 0.0);
    }
    assert!(penetrating > 20, "only {penetrating} penetrating cases");
}

#[test]
fn tetrahedron_face_distance() {
    let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let shape = ExactShape::new(&TrueShape::ConvexPolyhedron { points: pts }).unwrap();
    let n = 1.0 / 3.0_f64.sqrt();
    let c = [1.0 / 3.0; 3];
    for d in [-0.1, 0.05, 0.3, 1.0] {
        let p = [c[0] + d * n, c[1] + d * n, c[2] + d * n];
        let got = shape.signed_distance(&Placement::identity(), &Capsule { a: p, b: p, radius: 0.0 });
        // Inside (d < 0) the slanted face is the nearest one; outside its centroid is the closest point.
        assert_abs_diff_eq!(got, d, epsilon = 1e-9);
    }
}

#[test]
fn min_clearance_reports_the_closest_capsule() {
    let shape = ExactShape::new(&TrueShape::circle(0.4)).unwrap();
    let pl = Placement::planar(1.0, 1.4, 0.0);
    let caps = [
        Capsule { a: [0.0, 0.0, 0.0], b: [0.0, 0.5, 0.0], radius: 0.05 },
        Capsule { a: [0.0, 0.5, 0.0], b: [1.0, 0.9, 0.0], radius: 0.05 },
        Capsule { a: [3.0, 0.0, 0.0], b: [3.0, 1.0, 0.0], radius: 0.05 },
    ];
    let (d, i) = min_clearance(&shape, &pl, &caps);
    assert_eq!(i, 1);
    assert_abs_diff_eq!(d, point_segment([1.0, 1.4, 0.0], caps[1].a, caps[1].b) - 0.45, epsilon = 1e-12);
    assert_eq!(min_clearance(&shape, &pl, &[]), (f64::INFINITY, 0));
}

#[test]
fn invalid_shapes_are_rejected() {
    let bad = [
        TrueShape::Ball { radius: -1.0 },
        TrueShape::Ball { radius: f64::NAN },
        TrueShape::Cuboid { half_extents: [1.0, 0.0, 1.0] },
        TrueShape::Cylinder { radius: 1.0, half_height: f64::INFINITY },
        TrueShape::Cone { radius: 0.0, half_height: 1.0 },
        TrueShape::circle(-0.1),
        TrueShape::rectangle(0.4, -0.2),
        TrueShape::ConvexPolyhedron { points: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] },
        TrueShape::ConvexPolyhedron {
            points: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.5, 0.2, 0.0]],
        },
        TrueShape::ConvexPolyhedron {
            points: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, f64::NAN]],
        },
    ];
    for s in &bad {
        assert!(s.validate().is_err(), "{s:?} accepted");
        assert!(ExactShape::new(s).is_err(), "{s:?} built");
    }
    assert!(TrueShape::rectangle(0.46, 0.2).validate().is_ok());
    assert!(Placement::planar(1.0, 2.0, 0.7).validate().is_ok());
    let mut skew = Placement::identity();
    skew.rotation[0][1] = 0.1;
    assert!(skew.validate().is_err());
}

#[test]
fn never_nan_for_touching_and_degenerate_inputs() {
    let shapes = [
        TrueShape::Ball { radius: 0.5 },
        TrueShape::Cuboid { half_extents: [0.5, 0.5, 0.5] },
        TrueShape::Cylinder { radius: 0.5, half_height: 0.5 },
        TrueShape::Cone { radius: 0.5, half_height: 0.5 },
        TrueShape::ConvexPolyhedron {
            points: vec![
                [0.5, 0.0, 0.0],
                [-0.5, 0.0, 0.0],
                [0.0, 0.5, 0.0],
                [0.0, -0.5, 0.0],
                [0.0, 0.0, 0.5],
            ],
        },
    ];
    let caps = [
        Capsule { a: [0.0; 3], b: [0.0; 3], radius: 0.0 },
        Capsule { a: [0.5, 0.0, 0.0], b: [0.5, 0.0, 0.0], radius: 0.0 },
        Capsule { a: [-2.0, 0.0, 0.0], b: [2.0, 0.0, 0.0], radius: 0.1 },
        Capsule { a: [0.0, 0.0, -2.0], b: [0.0, 0.0, 2.0], radius: 0.0 },
        Capsule { a: [0.5, -1.0, 0.0], b: [0.5, 1.0, 0.0], radius: 0.0 },
    ];
    for s in &shapes {
        let e = ExactShape::new(s).unwrap();
        for c in &caps {
            assert!(!e.signed_distance(&Placement::identity(), c).is_nan(), "{s:?} {c:?}");
        }
    }
}
