//! Exact signed distances involving the arm's true collision bodies ([`Placed`]): body–obstacle and
//! body–body (self-clearance).
//!
//! Frames and units: metres, base frame; a [`Placed::Shape`] carries its shape → base transform.
//! Sign: the distance between the solids when apart, minus the penetration depth when they
//! overlap (as [`super::ExactShape::signed_distance`]).
//!
//! Accuracy, by pair:
//!
//! * capsule (sphere) with capsule (sphere): closed form (closest points of two segments);
//! * sphere (or a ball obstacle) with a box, cylinder or mesh hull: the exact distance from the
//!   centre to the solid (closed-form projections onto boxes and cylinders; for hulls the nearest
//!   of the facet triangles outside, the deepest facet plane inside), minus the radius;
//! * any other pair (a capsule with a box, two hulls, a hull with a cuboid obstacle…): parry's GJK
//!   distance when apart (relative tolerance about 5e-8) and its EPA depth when overlapping.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::PointQuery;
use parry3d_f64::query::details::{contact_support_map_support_map, distance_support_map_support_map};
use parry3d_f64::shape::{Cuboid, Cylinder, Segment, SupportMap};

use crate::avoidance::arm::Placed;
use crate::model::bodies::Shape;
use crate::model::chain::Transform;
use crate::scalar::{Mat3, Vec3, add_scaled, cross, dot, mat_t_vec, mat_vec, sub};

/// A body shape (box, cylinder, hull; spheres and capsules too) placed by `rot`, `trans` in some
/// common frame, as a parry support map.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodySupport<'a> {
    pub(crate) shape: &'a Shape,
    pub(crate) rot: Mat3<f64>,
    pub(crate) trans: Vec3<f64>,
}

impl SupportMap for BodySupport<'_> {
    fn local_support_point(&self, dir: Vector) -> Vector {
        // Direction in the shape frame: Rᵀ d; the support point back in the common frame: R s + t.
        let s = shape_support(self.shape, &mat_t_vec(&self.rot, &[dir.x, dir.y, dir.z]));
        let rs = mat_vec(&self.rot, &s);
        let p: Vec3<f64> = std::array::from_fn(|i| rs[i] + self.trans[i]);
        Vector::new(p[0], p[1], p[2])
    }
}

/// A support point of `shape` (its own frame) along `d`.
fn shape_support(shape: &Shape, d: &Vec3<f64>) -> Vec3<f64> {
    let sign = |v: f64| if v >= 0.0 { 1.0 } else { -1.0 };
    match shape {
        Shape::Sphere { radius } => scale(&unit(d), *radius),
        Shape::Capsule { half_length, radius } => {
            let u = scale(&unit(d), *radius);
            [u[0], u[1], u[2] + sign(d[2]) * half_length]
        }
        Shape::Cylinder { half_length, radius } => {
            let h = d[0].hypot(d[1]);
            let (x, y) = if h > 0.0 { (radius * d[0] / h, radius * d[1] / h) } else { (*radius, 0.0) };
            [x, y, sign(d[2]) * half_length]
        }
        Shape::Box { half_extents: e } => [sign(d[0]) * e[0], sign(d[1]) * e[1], sign(d[2]) * e[2]],
        Shape::Mesh { points, .. } => {
            let mut best = points[0];
            let mut v = dot(&best, d);
            for p in &points[1..] {
                let w = dot(p, d);
                if w > v {
                    v = w;
                    best = *p;
                }
            }
            best
        }
    }
}

/// Signed distance \[m\] from point `p` (shape frame) to the solid `shape`: the distance when outside,
/// minus the depth (distance to the boundary) when inside. Exact (closed form, or over the hull's
/// triangles and facet planes).
pub fn point_shape_signed_distance(shape: &Shape, p: &Vec3<f64>) -> f64 {
    let id = Pose::IDENTITY;
    let pt = Vector::new(p[0], p[1], p[2]);
    let projected = |proj: parry3d_f64::query::PointProjection| {
        let d =
            ((proj.point.x - p[0]).powi(2) + (proj.point.y - p[1]).powi(2) + (proj.point.z - p[2]).powi(2))
                .sqrt();
        if proj.is_inside { -d } else { d }
    };
    match shape {
        Shape::Sphere { radius } => norm(p) - radius,
        Shape::Capsule { half_length: h, radius } => {
            let z = p[2].clamp(-h, *h);
            norm(&[p[0], p[1], p[2] - z]) - radius
        }
        Shape::Cylinder { half_length, radius } => {
            // parry's cylinder is along y: (x, y, z) ↦ (x, z, −y).
            let q = Vector::new(p[0], p[2], -p[1]);
            projected(Cylinder::new(*half_length, *radius).project_point(&id, q, false))
        }
        Shape::Box { half_extents: e } => {
            projected(Cuboid::new(Vector::new(e[0], e[1], e[2])).project_point(&id, pt, false))
        }
        Shape::Mesh { points, triangles } => hull_signed_distance(points, triangles, p),
    }
}

/// Signed distance from `p` to the convex hull given by its outward triangles.
fn hull_signed_distance(points: &[[f64; 3]], triangles: &[[u32; 3]], p: &Vec3<f64>) -> f64 {
    let mut outside = false;
    let mut depth = f64::INFINITY;
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let n = cross(&sub(&b, &a), &sub(&c, &a));
        let len = norm(&n);
        if len <= 0.0 {
            continue;
        }
        let s = dot(&n, &sub(p, &a)) / len;
        if s > 0.0 {
            outside = true;
        }
        depth = depth.min(-s);
    }
    if !outside {
        return -depth;
    }
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            norm(&sub(p, &closest_on_triangle(p, &a, &b, &c)))
        })
        .fold(f64::INFINITY, f64::min)
}

/// The point of triangle `abc` closest to `p` (Voronoi regions of the vertices, edges and face).
pub(crate) fn closest_on_triangle(p: &Vec3<f64>, a: &Vec3<f64>, b: &Vec3<f64>, c: &Vec3<f64>) -> Vec3<f64> {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(&ab, &ap);
    let d2 = dot(&ac, &ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = sub(p, b);
    let d3 = dot(&ab, &bp);
    let d4 = dot(&ac, &bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return add_scaled(a, v, &ab);
    }
    let cp = sub(p, c);
    let d5 = dot(&ab, &cp);
    let d6 = dot(&ac, &cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return add_scaled(a, w, &ac);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return add_scaled(b, w, &sub(c, b));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    [a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w]
}

/// GJK distance when apart, minus the EPA depth when overlapping, between two support maps given
/// in one frame.
pub(crate) fn convex_signed_distance<G1: SupportMap + ?Sized, G2: SupportMap + ?Sized>(
    g1: &G1,
    g2: &G2,
) -> f64 {
    let id = Pose::IDENTITY;
    let d = distance_support_map_support_map(&id, g1, g2);
    if d.is_finite() && d > 0.0 {
        return d;
    }
    match contact_support_map_support_map(&id, g1, g2, 0.0) {
        Some(c) if c.dist.is_finite() => c.dist.min(0.0),
        _ => 0.0,
    }
}

/// Signed distance \[m\] between two placed bodies (see the [module documentation](self)).
pub fn placed_signed_distance(x: &Placed<'_>, y: &Placed<'_>) -> f64 {
    match (x, y) {
        (Placed::Capsule { a, b, radius: r1 }, Placed::Capsule { a: c, b: d, radius: r2 }) => {
            crate::avoidance::pair_distance::segment_segment_distance(a, b, c, d) - r1 - r2
        }
        (Placed::Capsule { a, b, radius }, Placed::Shape { shape, pose })
        | (Placed::Shape { shape, pose }, Placed::Capsule { a, b, radius }) => {
            if a == b {
                return point_shape_signed_distance(shape, &inverse_apply(pose, a)) - radius;
            }
            let seg = Segment::new(Vector::new(a[0], a[1], a[2]), Vector::new(b[0], b[1], b[2]));
            let body = BodySupport { shape, rot: pose.rot, trans: pose.trans };
            convex_signed_distance(&seg, &body) - radius
        }
        (Placed::Shape { shape: s1, pose: p1 }, Placed::Shape { shape: s2, pose: p2 }) => {
            let b1 = BodySupport { shape: s1, rot: p1.rot, trans: p1.trans };
            let b2 = BodySupport { shape: s2, rot: p2.rot, trans: p2.trans };
            convex_signed_distance(&b1, &b2)
        }
    }
}

/// Signed distance between a ball (centre `c`, radius `r`, base frame) and a placed body.
pub fn ball_placed_signed_distance(c: &Vec3<f64>, r: f64, body: &Placed<'_>) -> f64 {
    match body {
        Placed::Capsule { a, b, radius } => {
            let l = crate::avoidance::pair_distance::point_segment_closest(c, a, b);
            norm(&sub(c, &add_scaled(a, l, &sub(b, a)))) - radius - r
        }
        Placed::Shape { shape, pose } => point_shape_signed_distance(shape, &inverse_apply(pose, c)) - r,
    }
}

/// `Rᵀ (x − t)`.
fn inverse_apply(t: &Transform, x: &Vec3<f64>) -> Vec3<f64> {
    mat_t_vec(&t.rot, &sub(x, &t.trans))
}

fn norm(a: &Vec3<f64>) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: &Vec3<f64>) -> Vec3<f64> {
    let n = norm(a);
    if n > 0.0 { scale(a, 1.0 / n) } else { [1.0, 0.0, 0.0] }
}

fn scale(a: &Vec3<f64>, s: f64) -> Vec3<f64> {
    [a[0] * s, a[1] * s, a[2] * s]
}
