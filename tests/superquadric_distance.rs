//! Exact distances to convex superquadrics through their support map (issue 5, item 1):
//! (a) closed forms for spheres, circles, ellipses and ellipsoids to 1e-9;
//! (b) a dense numerical search over a sampled surface for every convex kind, to within the stated
//!     sampling resolution;
//! (c) the support map itself (on the surface, and maximal against sampled surface points);
//! (d) non-convex shapes rejected.

use elude::avoidance::clearance::{
    Capsule, ExactShape, PLANAR_HALF_HEIGHT, Placement, SuperquadricShape, superquadric_distance,
};
use elude::avoidance::obstacle::superquadric::Superquadric;

/// Small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0)];
            let l = norm(v);
            if l > 0.1 && l <= 1.0 {
                return [v[0] / l, v[1] / l, v[2] / l];
            }
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
fn point_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let s = if l2 > 0.0 { (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    norm(sub(p, [a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]]))
}

fn capsule(a: [f64; 3], b: [f64; 3], radius: f64) -> Capsule {
    Capsule { a, b, radius }
}

fn rotation_placement(rng: &mut Rng) -> Placement {
    // A random rotation from a random unit quaternion, and a random translation.
    let (w, x, y, z) = loop {
        let q = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let l = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        if l > 0.1 && l <= 1.0 {
            break (q[0] / l, q[1] / l, q[2] / l, q[3] / l);
        }
    };
    let rotation = [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ];
    Placement { rotation, translation: [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)] }
}

fn base_of(pl: &Placement, p: [f64; 3]) -> [f64; 3] {
    let r = &pl.rotation;
    [dot(r[0], p) + pl.translation[0], dot(r[1], p) + pl.translation[1], dot(r[2], p) + pl.translation[2]]
}

// ---------------------------------------------------------------------------------------------
// (a) Closed forms.

#[test]
fn sphere_matches_closed_form_including_penetration() {
    let mut rng = Rng(1);
    let r = 0.7;
    let shape = Superquadric::Sphere { r };
    let exact = SuperquadricShape::new(&shape).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let pl = rotation_placement(&mut rng);
        let c = pl.translation;
        let spread = 1.6;
        let a = [
            c[0] + rng.range(-spread, spread),
            c[1] + rng.range(-spread, spread),
            c[2] + rng.range(-spread, spread),
        ];
        let b = [
            c[0] + rng.range(-spread, spread),
            c[1] + rng.range(-spread, spread),
            c[2] + rng.range(-spread, spread),
        ];
        let rc = rng.range(0.0, 0.1);
        let want = point_segment(c, a, b) - r - rc;
        let got = exact.signed_distance(&pl, &capsule(a, b, rc));
        worst = worst.max((got - want).abs());
        assert!((got - want).abs() <= 1e-9, "sphere: got {got}, want {want} (segment {a:?}–{b:?})");
    }
    eprintln!("sphere: worst |error| {worst:.2e} m over 300 capsules (some penetrating)");
}

#[test]
fn circle_matches_planar_closed_form() {
    let mut rng = Rng(2);
    let r = 0.3;
    let shape = Superquadric::Circle { r };
    let exact = ExactShape::superquadric(&shape).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let pl = Placement::planar(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-3.0, 3.0));
        let c = pl.translation;
        let z = rng.range(-0.5, 0.5); // any height well inside the prism
        let a = [c[0] + rng.range(-1.0, 1.0), c[1] + rng.range(-1.0, 1.0), z];
        let b = [c[0] + rng.range(-1.0, 1.0), c[1] + rng.range(-1.0, 1.0), z];
        let rc = rng.range(0.0, 0.05);
        let want = point_segment([c[0], c[1], z], a, b) - r - rc;
        let got = exact.signed_distance(&pl, &capsule(a, b, rc));
        worst = worst.max((got - want).abs());
        assert!((got - want).abs() <= 1e-9, "circle: got {got}, want {want}");
    }
    eprintln!("circle: worst |error| {worst:.2e} m over 300 planar capsules (some penetrating)");
}

/// Points on a principal axis outside an ellipse or ellipsoid: the axis vertex is the closest point.
/// For the point `(X, 0, 0)`, `X > a`, the squared distance to the surface point with `x = a·c` is at
/// least `(a² − s²)c² − 2aXc + X² + s²` with `s = min(b, c)`, decreasing in `c ∈ [−1, 1]` when
/// `X ≥ a − s²/a`, which holds for every `X > a`: the distance is `X − a`. A segment crossing the axis
/// at `X` perpendicularly (in the plane `x = X`) has the same distance, since the solid lies in
/// `|x| ≤ a` (its closest point is interior: the kink of the support-map dual).
#[test]
fn ellipse_and_ellipsoid_axis_points_match_vertex_distance() {
    let mut rng = Rng(3);
    let shapes = [
        Superquadric::Ellipsoid { a: 0.9, b: 0.4, c: 0.25 },
        Superquadric::Ellipsoid { a: 0.2, b: 0.5, c: 1.1 },
        Superquadric::Ellipse { a: 0.66, b: 0.2 },
        Superquadric::Ellipse { a: 0.15, b: 0.8 },
    ];
    let mut worst: f64 = 0.0;
    for shape in shapes {
        let exact = SuperquadricShape::new(&shape).unwrap();
        let he = shape.half_extents();
        let axes = if shape.is_planar() { 2 } else { 3 };
        for _ in 0..40 {
            let pl = rotation_placement(&mut rng);
            let pl = if shape.is_planar() {
                Placement::planar(pl.translation[0], pl.translation[1], rng.range(-3.0, 3.0))
            } else {
                pl
            };
            let axis = (rng.next() * axes as f64) as usize % axes;
            let s = if rng.next() < 0.5 { -1.0 } else { 1.0 };
            let x = he[axis] + rng.range(0.01, 1.0);
            let mut p = [0.0; 3];
            p[axis] = s * x;
            let want = x - he[axis];
            // Point.
            let got = exact.signed_distance(&pl, &capsule(base_of(&pl, p), base_of(&pl, p), 0.0));
            worst = worst.max((got - want).abs());
            assert!((got - want).abs() <= 1e-9, "{shape:?}: point {p:?}: got {got}, want {want}");
            // Perpendicular segment through the axis point (in the plane for planar shapes).
            let other = (axis + 1) % axes;
            let (mut q1, mut q2) = (p, p);
            q1[other] -= rng.range(0.1, 1.0);
            q2[other] += rng.range(0.1, 1.0);
            let got = exact.signed_distance(&pl, &capsule(base_of(&pl, q1), base_of(&pl, q2), 0.02));
            worst = worst.max((got - (want - 0.02)).abs());
            assert!(
                (got - (want - 0.02)).abs() <= 1e-9,
                "{shape:?}: segment {q1:?}–{q2:?}: got {got}, want {}",
                want - 0.02
            );
        }
    }
    eprintln!("ellipse/ellipsoid axis cases: worst |error| {worst:.2e} m over 320 queries");
}

// ---------------------------------------------------------------------------------------------
// (b) Dense numerical search over a sampled surface.

/// Surface samples by radial projection of a grid on the faces of the bounding box (cube faces of
/// `k × k` cells; a square of `4k` edge cells for planar shapes, in the plane `z = 0`), using only
/// `Superquadric::value` (bisection on the sign of `S` along the ray, 60 steps). Returns the
/// samples and the sampling resolution `δ`: the largest distance between two corners of a grid cell
/// (every surface point lies in a cell, hence within `δ` of a sample).
fn sample_surface(shape: &Superquadric, k: usize) -> (Vec<[f64; 3]>, f64) {
    let he = shape.half_extents();
    let project = |u: [f64; 3]| -> [f64; 3] {
        let dir = [u[0] * he[0], u[1] * he[1], if shape.is_planar() { 0.0 } else { u[2] * he[2] }];
        let (mut lo, mut hi) = (0.0, 1.0 + 1e-9);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if shape.value(&[mid * dir[0], mid * dir[1], mid * dir[2]]) <= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        [lo * dir[0], lo * dir[1], lo * dir[2]]
    };
    let mut points = Vec::new();
    let mut delta: f64 = 0.0;
    let g = |i: usize| -1.0 + 2.0 * i as f64 / k as f64;
    if shape.is_planar() {
        // Square boundary, counter-clockwise.
        let corners = [[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]];
        let mut ring = Vec::new();
        for side in 0..4 {
            let (c0, c1) = (corners[side], corners[(side + 1) % 4]);
            for i in 0..k {
                let s = i as f64 / k as f64;
                ring.push(project([c0[0] + s * (c1[0] - c0[0]), c0[1] + s * (c1[1] - c0[1]), 0.0]));
            }
        }
        for i in 0..ring.len() {
            delta = delta.max(norm(sub(ring[i], ring[(i + 1) % ring.len()])));
        }
        return (ring, delta);
    }
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let (i1, i2) = ((axis + 1) % 3, (axis + 2) % 3);
            let grid: Vec<Vec<[f64; 3]>> = (0..=k)
                .map(|i| {
                    (0..=k)
                        .map(|j| {
                            let mut u = [0.0; 3];
                            u[axis] = side;
                            u[i1] = g(i);
                            u[i2] = g(j);
                            project(u)
                        })
                        .collect()
                })
                .collect();
            for i in 0..k {
                for j in 0..k {
                    let c = [grid[i][j], grid[i + 1][j], grid[i][j + 1], grid[i + 1][j + 1]];
                    for x in 0..4 {
                        for y in x + 1..4 {
                            delta = delta.max(norm(sub(c[x], c[y])));
                        }
                    }
                }
            }
            points.extend(grid.into_iter().flatten());
        }
    }
    (points, delta)
}

fn convex_shapes() -> Vec<Superquadric> {
    let mut out = vec![
        Superquadric::Sphere { r: 0.4 },
        Superquadric::Ellipsoid { a: 0.5, b: 0.3, c: 0.2 },
        Superquadric::Circle { r: 0.3 },
        Superquadric::Ellipse { a: 0.66, b: 0.2 },
    ];
    for n in [1, 2, 4] {
        out.push(Superquadric::Even { a: 0.5, b: 0.3, c: 0.4, n });
        out.push(Superquadric::Cylindrical { r: 0.3, h: 0.5, n });
        out.push(Superquadric::SuperEllipse { a: 0.46, b: 0.2, n });
        out.push(Superquadric::Trapezoid { a: 0.4, m: 0.3, d: 0.3, c: 0.25, n });
        out.push(Superquadric::Pyramid { m1: -0.3, d1: 0.35, m2: -0.2, d2: 0.3, c: 0.4, n });
        out.push(Superquadric::Cone { m: -0.3, d: 0.3, c: 0.4, n });
        out.push(Superquadric::Trapezoid2d { a: 0.4, m: 0.4, d: 0.3, n });
    }
    out.push(Superquadric::General { a: 0.5, b: 0.3, c: 0.4, l: 1, m: 2, n: 4 });
    out.push(Superquadric::General { a: 0.3, b: 0.45, c: 0.25, l: 3, m: 1, n: 2 });
    out
}

#[test]
fn distances_match_dense_surface_search_for_every_convex_kind() {
    let mut rng = Rng(4);
    let mut report = Vec::new();
    for shape in convex_shapes() {
        assert!(shape.is_convex(), "{shape:?} should be convex");
        let exact = SuperquadricShape::new(&shape).unwrap();
        let k = if shape.is_planar() { 4000 } else { 100 };
        let (samples, delta) = sample_surface(&shape, k);
        let he = shape.half_extents();
        let scale = he[0].max(he[1]).max(if shape.is_planar() { 0.0 } else { he[2] });
        let mut worst_gap: f64 = 0.0;
        for q in 0..24 {
            // Query points / segments around the shape, outside it (checked against the samples).
            let pick = |rng: &mut Rng| -> [f64; 3] {
                let mut d = rng.unit();
                if shape.is_planar() {
                    let l = d[0].hypot(d[1]);
                    d = [d[0] / l, d[1] / l, 0.0];
                }
                let rad = scale * rng.range(1.05, 2.5);
                [d[0] * rad, d[1] * rad, d[2] * rad]
            };
            let a = pick(&mut rng);
            let b = if q % 2 == 0 { a } else { pick(&mut rng) };
            let sampled = samples.iter().map(|y| point_segment(*y, a, b)).fold(f64::INFINITY, f64::min);
            // Skip the rare segments that pass through the solid (dense search measures the surface).
            let inside = (0..=200).any(|i| {
                let s = i as f64 / 200.0;
                shape.value(&[a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])])
                    <= 0.0
            });
            if inside {
                continue;
            }
            let got = exact.signed_distance(&Placement::identity(), &capsule(a, b, 0.0));
            let via = superquadric_distance(&shape, &Placement::identity(), &capsule(a, b, 0.0)).unwrap();
            assert_eq!(got, via);
            // The sampled distance is an upper bound, within δ of the exact one.
            assert!(got <= sampled + 1e-12, "{shape:?} {a:?}–{b:?}: exact {got} above sampled {sampled}");
            assert!(
                sampled - got <= delta,
                "{shape:?} {a:?}–{b:?}: exact {got}, sampled {sampled}, δ {delta}"
            );
            worst_gap = worst_gap.max(sampled - got);
        }
        report.push(format!(
            "{:>14} δ = {delta:.1e} m, worst sampled − exact = {worst_gap:.1e} m",
            shape.kind()
        ));
    }
    eprintln!("{}", report.join("\n"));
}

/// Points and segments inside report a negative signed distance, no larger in magnitude than the
/// depth bound of the dense search (the depth is the distance to the surface for a point inside).
#[test]
fn penetrating_points_are_negative_and_bounded_by_the_surface_distance() {
    let mut rng = Rng(5);
    for shape in convex_shapes() {
        let exact = SuperquadricShape::new(&shape).unwrap();
        let k = if shape.is_planar() { 4000 } else { 60 };
        let (samples, delta) = sample_surface(&shape, k);
        let he = shape.half_extents();
        for _ in 0..8 {
            let p = loop {
                let p = [
                    rng.range(-he[0], he[0]),
                    rng.range(-he[1], he[1]),
                    if shape.is_planar() { 0.0 } else { rng.range(-he[2], he[2]) },
                ];
                if shape.value(&p) < -0.05 {
                    break p;
                }
            };
            let got = exact.signed_distance(&Placement::identity(), &capsule(p, p, 0.0));
            let depth_sampled = samples.iter().map(|y| norm(sub(*y, p))).fold(f64::INFINITY, f64::min);
            assert!(got < 0.0, "{shape:?}: inside point {p:?} gave {got}");
            // Lower bound of the signed distance: −depth ≥ got, and the sampled depth is within δ.
            assert!(
                -got >= depth_sampled - delta - 1e-12,
                "{shape:?} {p:?}: got {got}, sampled depth {depth_sampled}"
            );
            assert!(
                -got <= depth_sampled + 1e-9,
                "{shape:?} {p:?}: got {got}, sampled depth {depth_sampled}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// (c) The support map.

#[test]
fn support_points_are_on_the_surface_and_maximal() {
    let mut rng = Rng(6);
    let mut shapes = convex_shapes();
    shapes.push(Superquadric::Even { a: 0.5, b: 0.3, c: 0.4, n: 64 });
    shapes.push(Superquadric::General { a: 0.5, b: 0.3, c: 0.4, l: 1, m: 64, n: 7 });
    for shape in shapes {
        let exact = SuperquadricShape::new(&shape).unwrap();
        let k = if shape.is_planar() { 2000 } else { 60 };
        let (samples, _) = sample_surface(&shape, k);
        for _ in 0..50 {
            let d = rng.unit();
            let x = exact.support_point(d);
            let s = shape.value(&x);
            assert!(s.abs() <= 1e-9, "{shape:?}: S(support({d:?})) = {s}");
            if shape.is_planar() {
                let want = if d[2] > 0.0 { PLANAR_HALF_HEIGHT } else { -PLANAR_HALF_HEIGHT };
                assert_eq!(x[2], want);
            }
            let h = dot(d, x);
            assert!((exact.support_value(d) - h).abs() <= 1e-15);
            // Samples of planar shapes lie at z = 0; the prism's support adds the z part.
            let hz = if shape.is_planar() { d[2] * x[2] } else { 0.0 };
            for y in &samples {
                assert!(h >= dot(d, *y) + hz - 1e-12, "{shape:?}: d·support < d·y for y = {y:?}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// (d) Non-convex shapes.

#[test]
fn non_convex_and_invalid_shapes_are_rejected() {
    let bad = Superquadric::Trapezoid2d { a: 1.0, m: 0.9, d: 1.0, n: 1 };
    assert!(bad.validate().is_ok() && !bad.is_convex());
    let err = SuperquadricShape::new(&bad).unwrap_err().to_string();
    assert!(err.contains("convex"), "{err}");
    assert!(ExactShape::superquadric(&bad).is_err());
    let c = capsule([2.0, 0.0, 0.0], [2.0, 1.0, 0.0], 0.0);
    assert!(superquadric_distance(&bad, &Placement::identity(), &c).is_err());
    let invalid = Superquadric::Sphere { r: -1.0 };
    assert!(SuperquadricShape::new(&invalid).is_err());
    let nan = capsule([f64::NAN, 0.0, 0.0], [2.0, 1.0, 0.0], 0.0);
    assert!(superquadric_distance(&Superquadric::Sphere { r: 1.0 }, &Placement::identity(), &nan).is_err());
}
