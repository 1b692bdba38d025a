//! Exact clearance between link capsules and the true shape of an obstacle (parry3d-f64 boundary).
//!
//! This is the only module where parry3d-f64 (and its glam math types) appear. It answers one
//! question, in plain `f64`: how far is a robot link, modelled as a [`Capsule`], from an obstacle of
//! known [`TrueShape`] placed by a [`Placement`]? The answer is used to *check* the avoidance
//! constraints (which work on smooth pseudo-distances), never inside differentiated code: nothing here
//! is generic over [`crate::scalar::Scalar`].
//!
//! # Frames and units
//!
//! * Lengths are metres, angles radians.
//! * A shape is described in its own local frame (centred at the origin; cylinder and cone axes
//!   along local `z`, cone apex at `+z`). A [`Placement`] maps local coordinates to base coordinates:
//!   `p_base = R·p_local + t`.
//! * Capsules are given in base coordinates.
//! * The planar scenarios put the arm in the plane `z = 0`; [`TrueShape::circle`] and
//!   [`TrueShape::rectangle`] are prisms tall enough ([`PLANAR_HALF_HEIGHT`]) that the 3-D distance to
//!   anything in that plane equals the planar distance.
//!
//! # Sign convention
//!
//! [`signed_distance`] is the minimum Euclidean distance between the capsule and the shape when
//! they are apart, `0` when they touch, and minus the penetration depth (the length of the shortest
//! translation that separates them) when they overlap.
//!
//! # Accuracy
//!
//! A capsule is a segment dilated by its radius, so its signed distance to a convex shape is the
//! segment's signed distance minus the radius (exact, also for penetration depths). Balls are handled
//! in closed form. For the other shapes:
//!
//! * apart: parry's GJK distance, polished because GJK stops at a relative tolerance of about 5e-8.
//!   The distance from `a + s·(b − a)` to a convex shape is convex in `s`; it is minimised by bisection
//!   on the sign of its derivative using parry's closed-form point projections (cuboid, cylinder,
//!   cone). Polyhedra keep the GJK value (GJK is exact on polytopes up to that tolerance);
//! * overlapping: the depth of the origin in `K = shape ⊕ (−segment)` is `min h_K(n)` over the
//!   normals of the smooth parts of `∂K`, which are known per shape: a finite set for cuboids and
//!   polyhedra (facet normals and edge × segment directions, so the result is exact), finite sets and
//!   one-parameter circles of normals for cylinders and cones (minimised by dense sampling and
//!   golden-section search, accurate to about 1e-12 m).
//!
//! This module does not use parry's EPA, `ConvexPolyhedron` or `SharedShape` (parry's `alloc`
//! feature is on only for the mesh hulls of [`crate::model::bodies`]); the depth computation above replaces
//! EPA, and polyhedra are a brute-force hull (facet planes, edges) behind parry's `SupportMap` trait.
//!
//! # Superquadrics themselves
//!
//! [`SuperquadricShape`] (also [`ExactShape::superquadric`] and [`superquadric_distance`]) measures
//! the exact distance to the convex superquadric surface `S = 0` rather than to the true shape it
//! approximates, through a support map (closed form for separable forms, a 1-D concave search for
//! tapered ones); the mathematics and the accuracy are documented in [`superquadric`].

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::PointQuery;
use parry3d_f64::query::details::distance_support_map_support_map;
use parry3d_f64::shape::{Ball, Cone, Cuboid, Cylinder, Segment, SupportMap};

pub mod bodies;

use crate::avoidance::arm::Placed;
use crate::avoidance::obstacle::superquadric::Superquadric;
use crate::error::check_finite;
use crate::{Error, Result};

pub mod superquadric;
pub use superquadric::{SuperquadricShape, superquadric_distance};

/// Half-height \[m\] of the prisms that model the planar obstacles [`TrueShape::circle`] and
/// [`TrueShape::rectangle`] (much larger than any planar workspace, so that the shortest way out of a
/// penetration is always in the plane).
pub const PLANAR_HALF_HEIGHT: f64 = 10.0;

/// A convex hull as vertices \[m\] and outward triangles (indices into the vertices).
pub type HullMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// The true (exact) geometry of an obstacle, in its local frame, centred at the local origin.
#[derive(Debug, Clone, PartialEq)]
pub enum TrueShape {
    /// A ball.
    Ball {
        /// Radius \[m\].
        radius: f64,
    },
    /// A rectangular box, axis-aligned in the local frame.
    Cuboid {
        /// Half side lengths along local x, y, z \[m\].
        half_extents: [f64; 3],
    },
    /// A solid circular cylinder with its axis along local `z`.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Half the length along local `z` \[m\].
        half_height: f64,
    },
    /// A solid circular cone with its axis along local `z`: base disc at `z = −half_height`, apex at
    /// `z = +half_height`.
    Cone {
        /// Radius of the base \[m\].
        radius: f64,
        /// Half the distance from base to apex \[m\].
        half_height: f64,
    },
    /// The convex hull of a set of points (local coordinates \[m\]).
    ConvexPolyhedron {
        /// The points; at least four, not all coplanar.
        points: Vec<[f64; 3]>,
    },
}

impl TrueShape {
    /// A planar disc of radius `radius` \[m\] for arms in the plane `z = 0`: a `z`-axis cylinder of
    /// half-height [`PLANAR_HALF_HEIGHT`].
    pub fn circle(radius: f64) -> Self {
        TrueShape::Cylinder { radius, half_height: PLANAR_HALF_HEIGHT }
    }

    /// A planar rectangle with half side lengths `half_x` × `half_y` \[m\] along local x and y, for arms in
    /// the plane `z = 0`: a cuboid of half-height [`PLANAR_HALF_HEIGHT`].
    pub fn rectangle(half_x: f64, half_y: f64) -> Self {
        TrueShape::Cuboid { half_extents: [half_x, half_y, PLANAR_HALF_HEIGHT] }
    }

    /// Support function `h(n) = max_{x ∈ shape} n·x` \[m·|n|\] in the shape's local frame (closed forms;
    /// the cone's apex is at `z = +half_height`).
    pub fn support(&self, n: [f64; 3]) -> f64 {
        match self {
            TrueShape::Ball { radius } => radius * norm(n),
            TrueShape::Cuboid { half_extents: h } => {
                h[0] * n[0].abs() + h[1] * n[1].abs() + h[2] * n[2].abs()
            }
            TrueShape::Cylinder { radius, half_height } => {
                radius * n[0].hypot(n[1]) + half_height * n[2].abs()
            }
            TrueShape::Cone { radius, half_height } => {
                (half_height * n[2]).max(-half_height * n[2] + radius * n[0].hypot(n[1]))
            }
            TrueShape::ConvexPolyhedron { points } => {
                points.iter().map(|p| dot(n, *p)).fold(f64::NEG_INFINITY, f64::max)
            }
        }
    }

    /// The circumradius about the local origin \[m\]: `max |x|` over the shape, or over its projection
    /// on the plane `z = 0` when `planar`.
    pub fn circumradius(&self, planar: bool) -> f64 {
        let r = |p: [f64; 3]| if planar { p[0].hypot(p[1]) } else { norm(p) };
        match self {
            TrueShape::Ball { radius } => *radius,
            TrueShape::Cuboid { half_extents } => r(*half_extents),
            TrueShape::Cylinder { radius, half_height } | TrueShape::Cone { radius, half_height } => {
                r([*radius, 0.0, *half_height])
            }
            TrueShape::ConvexPolyhedron { points } => points.iter().map(|p| r(*p)).fold(0.0, f64::max),
        }
    }

    /// A convex polyhedron's hull as vertices and outward (counter-clockwise seen from outside)
    /// triangles, in the local frame \[m\]; `None` for the other shapes and for degenerate point sets.
    pub fn hull(&self) -> Option<HullMesh> {
        match self {
            TrueShape::ConvexPolyhedron { points } => hull_triangles(points),
            _ => None,
        }
    }

    /// Checks that every size is positive and finite, and that a polyhedron has at least four points,
    /// all finite, not all coplanar.
    pub fn validate(&self) -> Result<()> {
        match self {
            TrueShape::Ball { radius } => positive("ball radius", *radius),
            TrueShape::Cuboid { half_extents } => {
                for (i, h) in half_extents.iter().enumerate() {
                    positive(&format!("cuboid half_extents[{i}]"), *h)?;
                }
                Ok(())
            }
            TrueShape::Cylinder { radius, half_height } => {
                positive("cylinder radius", *radius)?;
                positive("cylinder half_height", *half_height)
            }
            TrueShape::Cone { radius, half_height } => {
                positive("cone radius", *radius)?;
                positive("cone half_height", *half_height)
            }
            TrueShape::ConvexPolyhedron { points } => validate_points(points),
        }
    }
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::parameter(name, v, "a positive finite length [m]"))
    }
}

fn validate_points(points: &[[f64; 3]]) -> Result<()> {
    if points.len() < 4 {
        return Err(Error::parameter(
            "convex polyhedron point count",
            points.len(),
            "at least 4 non-coplanar points",
        ));
    }
    for (i, p) in points.iter().enumerate() {
        check_finite(&format!("convex polyhedron points[{i}]"), p)?;
    }
    // Farthest-point construction of a tetrahedron; its volume measures non-coplanarity.
    let p0 = points[0];
    let far = |f: &dyn Fn(&[f64; 3]) -> f64| -> (usize, f64) {
        points.iter().enumerate().map(|(i, p)| (i, f(p))).fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
    };
    let (i1, d1) = far(&|p| norm(sub(*p, p0)));
    let p1 = points[i1];
    let e1 = sub(p1, p0);
    let (i2, _) = far(&|p| norm(cross(e1, sub(*p, p0))));
    let e2 = sub(points[i2], p0);
    let n = cross(e1, e2);
    let (_, vol) = far(&|p| dot(n, sub(*p, p0)).abs());
    // `vol` is 6× the tetrahedron volume; compare with the cube of the extent.
    if !(d1 > 0.0 && vol > 1e-12 * d1 * d1 * d1) {
        return Err(Error::parameter(
            "convex polyhedron points",
            format!("{} points spanning a flat set", points.len()),
            "at least 4 non-coplanar points",
        ));
    }
    Ok(())
}

/// A rigid placement of a shape: `p_base = rotation·p_local + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Rotation matrix, stored as rows (`rotation[row][col]`), mapping shape-local directions to base
    /// directions. Must be a proper rotation (orthonormal, determinant +1).
    pub rotation: [[f64; 3]; 3],
    /// Position of the shape's local origin in base coordinates \[m\].
    pub translation: [f64; 3],
}

impl Placement {
    /// The identity placement (shape frame = base frame).
    pub fn identity() -> Self {
        Placement { rotation: crate::scalar::IDENTITY, translation: [0.0; 3] }
    }

    /// A placement in the plane: translation `(x, y, 0)` \[m\] and rotation by `angle` \[rad\] about `z`.
    pub fn planar(x: f64, y: f64, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Placement { rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], translation: [x, y, 0.0] }
    }

    /// Checks that all entries are finite and that the rotation is orthonormal with determinant +1
    /// (to 1e-9).
    pub fn validate(&self) -> Result<()> {
        check_finite("placement translation", &self.translation)?;
        for (i, row) in self.rotation.iter().enumerate() {
            check_finite(&format!("placement rotation[{i}]"), row)?;
        }
        let r = &self.rotation;
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((dot(r[i], r[j]) - want).abs());
            }
        }
        let det = dot(r[0], cross(r[1], r[2]));
        if worst > 1e-9 || (det - 1.0).abs() > 1e-9 {
            return Err(Error::parameter(
                "placement rotation",
                format!("{r:?}"),
                "an orthonormal matrix with determinant +1",
            ));
        }
        Ok(())
    }

    /// Base → shape-local coordinates: `Rᵀ·(p − t)`.
    fn local_of(&self, p: [f64; 3]) -> [f64; 3] {
        let d = sub(p, self.translation);
        let r = &self.rotation;
        [
            r[0][0] * d[0] + r[1][0] * d[1] + r[2][0] * d[2],
            r[0][1] * d[0] + r[1][1] * d[1] + r[2][1] * d[2],
            r[0][2] * d[0] + r[1][2] * d[1] + r[2][2] * d[2],
        ]
    }
}

impl Default for Placement {
    fn default() -> Self {
        Placement::identity()
    }
}

/// A link volume: the set of points within `radius` of the segment `a`–`b` (base coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// First end of the core segment \[m\].
    pub a: [f64; 3],
    /// Second end of the core segment \[m\]; `a == b` makes the capsule a ball.
    pub b: [f64; 3],
    /// Radius \[m\], non-negative.
    pub radius: f64,
}

/// The convex hull of a point set: parry support map plus the facet planes and edge directions found
/// by brute force at construction (obstacle hulls are small).
#[derive(Debug, Clone)]
struct Hull {
    points: Vec<[f64; 3]>,
    /// Outward unit normals `n` and offsets `o` of the facet planes `n·x = o`.
    planes: Vec<([f64; 3], f64)>,
    /// Directions of the hull edges (not normalised).
    edges: Vec<[f64; 3]>,
}

impl Hull {
    fn new(points: &[[f64; 3]]) -> Option<Hull> {
        let extent = points.iter().map(|p| norm(sub(*p, points[0]))).fold(0.0, f64::max);
        let tol = 1e-10 * extent.max(f64::MIN_POSITIVE);
        // The facet planes: from parry's hull triangles when each is a supporting plane of all the
        // points; otherwise every supporting plane through three points.
        let planes =
            fast_facet_planes(points, extent, tol).unwrap_or_else(|| facet_planes(points, extent, tol));
        if planes.len() < 4 {
            return None;
        }
        let n = points.len();
        let on = |p: &[f64; 3], (m, o): &([f64; 3], f64)| (dot(*m, *p) - o).abs() <= tol;
        let mut edges = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let shared = planes.iter().filter(|pl| on(&points[i], pl) && on(&points[j], pl)).count();
                if shared >= 2 {
                    edges.push(sub(points[j], points[i]));
                }
            }
        }
        Some(Hull { points: points.to_vec(), planes, edges })
    }

    fn support(&self, n: [f64; 3]) -> f64 {
        self.points.iter().map(|p| dot(n, *p)).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The facet planes of the hull of `points` from parry's hull triangles: `None` when a triangle's
/// plane is not a supporting plane of all the points (then [`facet_planes`] decides). O(n log n + T·n).
fn fast_facet_planes(points: &[[f64; 3]], extent: f64, tol: f64) -> Option<Vec<([f64; 3], f64)>> {
    let (hv, ht) = hull_triangles(points)?;
    let mut planes = Vec::new();
    for t in &ht {
        add_supporting_plane(points, t.map(|i| hv[i as usize]), extent, tol, &mut planes)?;
    }
    Some(planes)
}

/// The facet planes of the hull of `points`: every supporting plane through three of them (O(n⁴)).
fn facet_planes(points: &[[f64; 3]], extent: f64, tol: f64) -> Vec<([f64; 3], f64)> {
    let n = points.len();
    let mut planes = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                // A plane cutting through the points is no facet: skip it.
                let _ =
                    add_supporting_plane(points, [points[i], points[j], points[k]], extent, tol, &mut planes);
            }
        }
    }
    planes
}

/// Adds the plane through `tri` to `planes` when all `points` lie on one side of it (oriented
/// outwards) and it is not known yet. `None` when the plane cuts through the points; `Some(())`
/// otherwise (also for a degenerate triangle, which adds nothing).
fn add_supporting_plane(
    points: &[[f64; 3]],
    tri: [[f64; 3]; 3],
    extent: f64,
    tol: f64,
    planes: &mut Vec<([f64; 3], f64)>,
) -> Option<()> {
    let c = cross(sub(tri[1], tri[0]), sub(tri[2], tri[0]));
    let len = norm(c);
    if len <= tol * extent {
        return Some(());
    }
    let u = [c[0] / len, c[1] / len, c[2] / len];
    let o = dot(u, tri[0]);
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        let v = dot(u, *p) - o;
        (lo.min(v), hi.max(v))
    });
    let plane = if hi <= tol {
        (u, o)
    } else if lo >= -tol {
        ([-u[0], -u[1], -u[2]], -o)
    } else {
        return None;
    };
    let known = planes.iter().any(|(m, p)| norm(sub(*m, plane.0)) <= 1e-9 && (p - plane.1).abs() <= tol);
    if !known {
        planes.push(plane);
    }
    Some(())
}

/// The convex hull of `points` as vertices and outward triangles (parry3d-f64's `try_convex_hull`);
/// `None` when it cannot be built (fewer than four points, or all on a plane).
fn hull_triangles(points: &[[f64; 3]]) -> Option<HullMesh> {
    let pts: Vec<Vector> = points.iter().map(|p| vector(*p)).collect();
    let (hv, ht) = parry3d_f64::transformation::try_convex_hull(&pts).ok()?;
    (ht.len() >= 4).then(|| (hv.into_iter().map(array).collect(), ht))
}

impl SupportMap for Hull {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let d = array(dir);
        let mut best = self.points[0];
        let mut best_v = dot(d, best);
        for p in &self.points[1..] {
            let v = dot(d, *p);
            if v > best_v {
                best_v = v;
                best = *p;
            }
        }
        vector(best)
    }
}

/// The shape, in parry's local conventions.
#[derive(Debug, Clone)]
enum Inner {
    Ball(Ball),
    Cuboid(Cuboid),
    /// Parry cylinders and cones have their axis along local `y`; see [`ExactShape::to_parry`].
    Cylinder(Cylinder),
    Cone(Cone),
    Polyhedron(Hull),
    /// A convex superquadric (our local frame; no axis change).
    Superquadric(Box<SuperquadricShape>),
}

/// A [`TrueShape`] turned into its parry counterpart once, ready for repeated distance queries.
#[derive(Debug, Clone)]
pub struct ExactShape {
    inner: Inner,
}

impl ExactShape {
    /// Validates `shape` and builds its parry counterpart.
    pub fn new(shape: &TrueShape) -> Result<Self> {
        shape.validate()?;
        let inner = match shape {
            TrueShape::Ball { radius } => Inner::Ball(Ball::new(*radius)),
            TrueShape::Cuboid { half_extents } => Inner::Cuboid(Cuboid::new(vector(*half_extents))),
            TrueShape::Cylinder { radius, half_height } => {
                Inner::Cylinder(Cylinder::new(*half_height, *radius))
            }
            TrueShape::Cone { radius, half_height } => Inner::Cone(Cone::new(*half_height, *radius)),
            TrueShape::ConvexPolyhedron { points } => {
                Inner::Polyhedron(Hull::new(points).ok_or_else(|| {
                    Error::parameter(
                        "convex polyhedron points",
                        format!("{} points", points.len()),
                        "points whose convex hull is a non-degenerate solid",
                    )
                })?)
            }
        };
        Ok(ExactShape { inner })
    }

    /// The exact shape of a convex superquadric itself (its support map, [`SuperquadricShape`]), so
    /// that [`ExactShape::signed_distance`] and [`min_clearance`] measure the Euclidean distance to the
    /// surface `S = 0`. Errors for invalid or non-convex superquadrics.
    pub fn superquadric(shape: &Superquadric) -> Result<Self> {
        Ok(ExactShape { inner: Inner::Superquadric(Box::new(SuperquadricShape::new(shape)?)) })
    }

    /// Signed distance \[m\] between `capsule` and this shape placed by `placement`: the minimum
    /// Euclidean distance when apart, minus the penetration depth when overlapping (see the
    /// [module documentation](self)). Never NaN for finite input.
    pub fn signed_distance(&self, placement: &Placement, capsule: &Capsule) -> f64 {
        let a = self.to_parry(placement.local_of(capsule.a));
        let b = self.to_parry(placement.local_of(capsule.b));
        let d = match &self.inner {
            // Closed form: distance from the centre to the segment, minus the ball radius.
            Inner::Ball(ball) => norm(closest_on_segment(a, b, [0.0; 3])) - ball.radius,
            Inner::Superquadric(s) => s.segment_signed_distance(a, b),
            _ => self.segment_signed_distance(a, b),
        };
        d - capsule.radius
    }

    /// Whether the point `p` (base coordinates \[m\]) lies in this shape placed by `placement`
    /// (boundary included, up to rounding). Cheaper than [`ExactShape::signed_distance`] when only
    /// the side matters (e.g. to trace an outline).
    pub fn contains(&self, placement: &Placement, p: [f64; 3]) -> bool {
        let l = self.to_parry(placement.local_of(p));
        match &self.inner {
            Inner::Ball(s) => norm(l) <= s.radius,
            Inner::Cuboid(s) => s.contains_local_point(vector(l)),
            Inner::Cylinder(s) => s.contains_local_point(vector(l)),
            Inner::Cone(s) => s.contains_local_point(vector(l)),
            Inner::Polyhedron(h) => h.planes.iter().all(|(n, o)| dot(*n, l) <= *o),
            Inner::Superquadric(s) => s.superquadric().value(&l) <= 0.0,
        }
    }

    /// Signed distance \[m\] between a placed arm body ([`Placed`]) and this shape placed by
    /// `placement` (accuracy per pair in [`bodies`]).
    pub fn placed_signed_distance(&self, placement: &Placement, body: &Placed<'_>) -> f64 {
        let (shape, pose) = match body {
            Placed::Capsule { a, b, radius } => {
                return self.signed_distance(placement, &Capsule { a: *a, b: *b, radius: *radius });
            }
            Placed::Shape { shape, pose } => (shape, pose),
        };
        if let Inner::Ball(ball) = &self.inner {
            return bodies::ball_placed_signed_distance(&placement.translation, ball.radius, body);
        }
        // The body in parry-local obstacle coordinates: x ↦ M·Pᵀ·(R x + t − t_obs).
        let local = |v: [f64; 3]| {
            let r = &placement.rotation;
            let l = [
                r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
                r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
                r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
            ];
            self.to_parry(l)
        };
        let cols: [[f64; 3]; 3] =
            std::array::from_fn(|j| local([pose.rot[0][j], pose.rot[1][j], pose.rot[2][j]]));
        let rot = std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i]));
        let trans = local(sub(pose.trans, placement.translation));
        let support = bodies::BodySupport { shape, rot, trans };
        match &self.inner {
            Inner::Ball(s) => bodies::convex_signed_distance(&support, s),
            Inner::Cuboid(s) => bodies::convex_signed_distance(&support, s),
            Inner::Cylinder(s) => bodies::convex_signed_distance(&support, s),
            Inner::Cone(s) => bodies::convex_signed_distance(&support, s),
            Inner::Polyhedron(s) => bodies::convex_signed_distance(&support, s),
            Inner::Superquadric(s) => bodies::convex_signed_distance(&support, s.as_ref()),
        }
    }

    /// Shape-local coordinates (ours) → parry-local coordinates. Parry's cylinder and cone axes are
    /// local `y`; ours are local `z`. The proper rotation `(x, y, z) ↦ (x, z, −y)` maps our `z` onto
    /// parry's `y`.
    fn to_parry(&self, p: [f64; 3]) -> [f64; 3] {
        match self.inner {
            Inner::Cylinder(_) | Inner::Cone(_) => [p[0], p[2], -p[1]],
            _ => p,
        }
    }

    /// Support function `h(n) = max_{x ∈ shape} n·x` (parry-local, `n` unit).
    fn support(&self, n: [f64; 3]) -> f64 {
        match &self.inner {
            Inner::Ball(s) => s.radius * norm(n),
            Inner::Cuboid(s) => {
                let h = array(s.half_extents);
                h[0] * n[0].abs() + h[1] * n[1].abs() + h[2] * n[2].abs()
            }
            Inner::Cylinder(s) => s.radius * n[0].hypot(n[2]) + s.half_height * n[1].abs(),
            Inner::Cone(s) => (s.half_height * n[1]).max(-s.half_height * n[1] + s.radius * n[0].hypot(n[2])),
            Inner::Polyhedron(h) => h.support(n),
            Inner::Superquadric(s) => s.support_value(n),
        }
    }

    /// Distance from an outside point (parry-local) to the shape, with the slope sign `(p − proj)·ab`;
    /// `None` when the point is inside or when no exact projection exists.
    fn outside_point(&self, p: [f64; 3], ab: [f64; 3]) -> Option<(f64, f64)> {
        let proj = match &self.inner {
            Inner::Ball(s) => s.project_local_point(vector(p), true),
            Inner::Cuboid(s) => s.project_local_point(vector(p), true),
            Inner::Cylinder(s) => s.project_local_point(vector(p), true),
            Inner::Cone(s) => s.project_local_point(vector(p), true),
            Inner::Polyhedron(_) | Inner::Superquadric(_) => return None,
        };
        if proj.is_inside {
            return None;
        }
        let diff = sub(p, array(proj.point));
        Some((norm(diff), dot(diff, ab)))
    }

    /// Signed distance between the segment `a`–`b` (parry-local) and the shape.
    fn segment_signed_distance(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        let ab = sub(b, a);
        let segment = Segment::new(vector(a), vector(b));
        let id = Pose::IDENTITY;
        let gjk = match &self.inner {
            Inner::Ball(s) => distance_support_map_support_map(&id, &segment, s),
            Inner::Cuboid(s) => distance_support_map_support_map(&id, &segment, s),
            Inner::Cylinder(s) => distance_support_map_support_map(&id, &segment, s),
            Inner::Cone(s) => distance_support_map_support_map(&id, &segment, s),
            Inner::Polyhedron(s) => distance_support_map_support_map(&id, &segment, s),
            Inner::Superquadric(s) => return s.segment_signed_distance(a, b),
        };
        // GJK stops at a relative tolerance of about 5e-8 and reports 0 when it fails: polish with
        // exact point projections. Both values are lengths of actual point pairs (upper bounds).
        let polished = self.polish_separated(a, ab);
        let separation = match (gjk.is_finite() && gjk > 0.0, polished) {
            (_, Some(p)) if p <= 0.0 => 0.0,
            (true, Some(p)) => gjk.min(p),
            (false, Some(p)) => p,
            (true, None) => gjk,
            (false, None) => 0.0,
        };
        if separation > 0.0 {
            return separation;
        }
        // Touching or overlapping: the depth of the origin in the configuration-space obstacle
        // K = shape ⊕ (−segment), i.e. min over unit n of h_K(n).
        // A negative depth proves separation by at least −depth (a fallback for GJK failures).
        -self.depth(a, b)
    }

    /// `h_K(n) = h_shape(n) − min(n·a, n·b)`: the support of `shape ⊕ (−segment)` along unit `n`.
    fn cso_support(&self, a: [f64; 3], b: [f64; 3], n: [f64; 3]) -> f64 {
        self.support(n) - dot(n, a).min(dot(n, b))
    }

    /// The depth of the origin inside `K = shape ⊕ (−segment)`: `min_n h_K(n)` over the normals of the
    /// smooth parts of `∂K` (the closest boundary point of a convex body to an interior point is a
    /// smooth point). Candidates that are not such normals only add values `≥` the depth, so the
    /// minimum is exact. A negative result means the two are in fact apart.
    fn depth(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        let d = sub(b, a);
        let dn = norm(d);
        let dir = if dn > 0.0 { Some([d[0] / dn, d[1] / dn, d[2] / dn]) } else { None };
        let h = |n: [f64; 3]| self.cso_support(a, b, n);
        let mut best = f64::INFINITY;
        let try_axis = |best: &mut f64, n: [f64; 3]| {
            let len = norm(n);
            if len > 1e-12 {
                let u = [n[0] / len, n[1] / len, n[2] / len];
                *best = best.min(h(u)).min(h([-u[0], -u[1], -u[2]]));
            }
        };
        const E: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        match &self.inner {
            Inner::Ball(s) => {
                best = s.radius - norm(closest_on_segment(a, b, [0.0; 3]));
            }
            Inner::Cuboid(_) => {
                // K is a zonotope with generators e₁, e₂, e₃, d: facet normals eᵢ and eᵢ × d.
                for e in E {
                    try_axis(&mut best, e);
                    if let Some(u) = dir {
                        try_axis(&mut best, cross(e, u));
                    }
                }
            }
            Inner::Polyhedron(hull) => {
                // Facets of K: facets of the hull and (hull edge) × d.
                for (n, _) in &hull.planes {
                    best = best.min(h(*n));
                }
                if let Some(u) = dir {
                    for e in &hull.edges {
                        let en = norm(*e);
                        try_axis(&mut best, cross([e[0] / en, e[1] / en, e[2] / en], u));
                    }
                }
            }
            Inner::Cylinder(s) => {
                // Cylinder = disc ⊕ axis segment. Smooth parts of ∂K: the caps (±y), the side (normals
                // with n_y = 0, closed form below) and disc rim ⊕ segment (normals ⊥ d).
                try_axis(&mut best, E[1]);
                let planar = dist_2d_origin_segment([a[0], a[2]], [b[0], b[2]]);
                best = best.min(s.radius - planar);
                if let Some(u) = dir {
                    try_axis(&mut best, cross(E[1], u));
                    best = best.min(min_on_great_circle(u, &h));
                }
            }
            Inner::Superquadric(s) => {
                best = -s.segment_signed_distance(a, b);
            }
            Inner::Cone(s) => {
                // Smooth parts of ∂K: the base (−y), the lateral surface (normals with n_y = sin α, a
                // small circle), base rim ⊕ segment (normals ⊥ d).
                try_axis(&mut best, E[1]);
                let l = s.radius.hypot(2.0 * s.half_height);
                let (sy, cy) = (s.radius / l, 2.0 * s.half_height / l);
                let f = |t: f64| {
                    let (st, ct) = t.sin_cos();
                    h([cy * ct, sy, cy * st])
                };
                best = best.min(min_periodic(&f));
                if let Some(u) = dir {
                    best = best.min(min_on_great_circle(u, &h));
                }
            }
        }
        best
    }

    /// Minimum over `s ∈ [0, 1]` of the point distance `g(s) = dist(a + s·ab, shape)`, which is convex
    /// in `s`, by bisection on the sign of `g′(s) ∝ (p − proj(p))·ab`. `Some(0)` as soon as a probed
    /// point is inside the shape; `None` when the shape has no exact point projection.
    fn polish_separated(&self, a: [f64; 3], ab: [f64; 3]) -> Option<f64> {
        if matches!(self.inner, Inner::Polyhedron(_) | Inner::Superquadric(_)) {
            return None;
        }
        let probe = |s: f64| self.outside_point(add_scaled(a, s, ab), ab);
        let Some((g0, s0)) = probe(0.0) else { return Some(0.0) };
        if s0 >= 0.0 {
            return Some(g0);
        }
        let Some((g1, s1)) = probe(1.0) else { return Some(0.0) };
        if s1 <= 0.0 {
            return Some(g1);
        }
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let mut best = g0.min(g1);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let Some((g, slope)) = probe(mid) else { return Some(0.0) };
            best = best.min(g);
            if slope < 0.0 {
                lo = mid;
            } else if slope > 0.0 {
                hi = mid;
            } else {
                break;
            }
        }
        Some(best)
    }
}

/// Distance from the origin to the planar segment `a`–`b`.
fn dist_2d_origin_segment(a: [f64; 2], b: [f64; 2]) -> f64 {
    let c = closest_on_segment([a[0], a[1], 0.0], [b[0], b[1], 0.0], [0.0; 3]);
    c[0].hypot(c[1])
}

/// Minimum of `f(n)` over the unit vectors `n ⊥ u` (`u` unit).
fn min_on_great_circle(u: [f64; 3], f: &dyn Fn([f64; 3]) -> f64) -> f64 {
    // An orthonormal basis (e1, e2) of the plane ⊥ u.
    let helper = if u[0].abs() < 0.6 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let e1 = cross(u, helper);
    let l1 = norm(e1);
    let e1 = [e1[0] / l1, e1[1] / l1, e1[2] / l1];
    let e2 = cross(u, e1);
    min_periodic(&|t: f64| {
        let (s, c) = t.sin_cos();
        f([c * e1[0] + s * e2[0], c * e1[1] + s * e2[1], c * e1[2] + s * e2[2]])
    })
}

/// Minimum of a 2π-periodic function: dense sampling, then golden-section search around every
/// sampled local minimum.
fn min_periodic(f: &dyn Fn(f64) -> f64) -> f64 {
    const N: usize = 96;
    let step = std::f64::consts::TAU / N as f64;
    let v: Vec<f64> = (0..N).map(|k| f(k as f64 * step)).collect();
    let mut best = v.iter().copied().fold(f64::INFINITY, f64::min);
    for k in 0..N {
        let (prev, next) = (v[(k + N - 1) % N], v[(k + 1) % N]);
        if v[k] <= prev && v[k] <= next {
            best = best.min(golden_min(f, (k as f64 - 1.0) * step, (k as f64 + 1.0) * step));
        }
    }
    best
}

/// Golden-section minimisation of `f` on `[lo, hi]`; returns the smallest value seen.
fn golden_min(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let r = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    let mut best = f1.min(f2);
    for _ in 0..80 {
        if f1 < f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        }
        best = best.min(f1).min(f2);
        if hi - lo <= 1e-15 {
            break;
        }
    }
    best
}

/// Signed distance \[m\] between `capsule` (base coordinates) and `shape` placed by `placement`:
/// positive separation, or minus the penetration depth. Builds the parry shape on every call; use
/// [`ExactShape::signed_distance`] in loops. An invalid shape (see [`TrueShape::validate`]) yields NaN.
pub fn signed_distance(shape: &TrueShape, placement: &Placement, capsule: &Capsule) -> f64 {
    match ExactShape::new(shape) {
        Ok(exact) => exact.signed_distance(placement, capsule),
        Err(_) => f64::NAN,
    }
}

/// The smallest signed distance \[m\] between `shape` (placed by `placement`) and any of `capsules`,
/// with the index of the capsule that attains it (the first one on ties). Returns `(+∞, 0)` for an
/// empty slice.
pub fn min_clearance(shape: &ExactShape, placement: &Placement, capsules: &[Capsule]) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for (i, c) in capsules.iter().enumerate() {
        let d = shape.signed_distance(placement, c);
        if d < best.0 {
            best = (d, i);
        }
    }
    best
}

// ---------------------------------------------------------------------------------------------
// Private helpers: plain-array arithmetic and the glam conversions.

fn vector(p: [f64; 3]) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

fn array(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add_scaled(a: [f64; 3], s: f64, b: [f64; 3]) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The point of the segment `a`–`b` closest to `p`.
fn closest_on_segment(a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    if l2 <= 0.0 {
        return a;
    }
    let s = (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0);
    add_scaled(a, s, ab)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The facet planes from parry's hull triangles are the supporting planes through three points
    /// (the brute-force definition), as sets: a cube with points on its faces and edges, a frustum
    /// with 24 coplanar points per cap, and seeded random clouds.
    #[test]
    fn fast_facet_planes_match_the_brute_force_ones() {
        use rand_chacha::ChaCha8Rng;
        use rand_chacha::rand_core::{RngCore, SeedableRng};
        let mut clouds: Vec<Vec<[f64; 3]>> = vec![];
        let mut cube = vec![];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    if (i, j, k) != (1, 1, 1) {
                        cube.push([i as f64 - 1.0, j as f64 - 1.0, k as f64 - 1.0]);
                    }
                }
            }
        }
        clouds.push(cube);
        let frustum = (0..48)
            .map(|i| {
                let (r, z) = if i < 24 { (0.10288, -0.12) } else { (0.01816, 0.12) };
                let a = (i % 24) as f64 * std::f64::consts::TAU / 24.0;
                [r * a.cos(), r * a.sin(), z]
            })
            .collect();
        clouds.push(frustum);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        for n in [4, 10, 40] {
            clouds.push((0..n).map(|_| [u(), 0.3 * u(), 2.0 * u()]).collect());
        }
        for (c, points) in clouds.iter().enumerate() {
            let extent = points.iter().map(|p| norm(sub(*p, points[0]))).fold(0.0, f64::max);
            let tol = 1e-10 * extent;
            let fast =
                fast_facet_planes(points, extent, tol).expect("parry's hull triangles support the cloud");
            let slow = facet_planes(points, extent, tol);
            assert_eq!(fast.len(), slow.len(), "cloud {c}");
            for (n, o) in &fast {
                assert!(
                    slow.iter().any(|(m, p)| norm(sub(*m, *n)) <= 1e-9 && (p - o).abs() <= 1e-9),
                    "cloud {c}: plane {n:?}, {o} not among the brute-force planes"
                );
            }
        }
    }

    /// `contains` agrees with the sign of the exact signed distance at seeded points around every
    /// kind of shape, placed off the origin and turned (points within 1e-9 m of the surface skipped).
    #[test]
    fn contains_agrees_with_the_signed_distance() {
        use rand_chacha::ChaCha8Rng;
        use rand_chacha::rand_core::{RngCore, SeedableRng};
        let shapes = [
            TrueShape::Ball { radius: 0.3 },
            TrueShape::Cuboid { half_extents: [0.3, 0.2, 0.1] },
            TrueShape::Cylinder { radius: 0.2, half_height: 0.3 },
            TrueShape::Cone { radius: 0.25, half_height: 0.2 },
            TrueShape::ConvexPolyhedron {
                points: vec![
                    [0.0, 0.0, 0.0],
                    [0.4, 0.0, 0.0],
                    [0.0, 0.3, 0.0],
                    [0.0, 0.0, 0.2],
                    [0.2, 0.2, 0.2],
                ],
            },
        ];
        let (s, c) = 0.7f64.sin_cos();
        let placement = Placement {
            rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            translation: [0.5, -0.2, 0.1],
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let mut checked = [0usize; 2];
        for shape in &shapes {
            let exact = ExactShape::new(shape).unwrap();
            for _ in 0..2000 {
                let p = [0.5 + 0.7 * u(), -0.2 + 0.7 * u(), 0.1 + 0.7 * u()];
                let d = exact.signed_distance(&placement, &Capsule { a: p, b: p, radius: 0.0 });
                if d.abs() > 1e-9 {
                    assert_eq!(exact.contains(&placement, p), d < 0.0, "{shape:?} at {p:?}: d = {d}");
                    checked[(d < 0.0) as usize] += 1;
                }
            }
        }
        assert!(checked[0] > 1000 && checked[1] > 500, "{checked:?}");
    }
}
