//! Signed distances between body primitives (spheres, capsules) with exact first and second
//! derivatives, for self-collision avoidance.
//!
//! A sphere is a centre `c` and a radius `r`; a capsule is a segment `a`–`b` (its skeleton) and a
//! radius `r`. Points are in one common frame (the base frame, in practice), in \[m\]. The distance
//! between the surfaces of two bodies is
//!
//! `d = ‖x₁ − x₂‖ − r₁ − r₂` \[m\],
//!
//! where `x₁`, `x₂` are the closest points of the two skeletons (negative when the bodies overlap).
//! Names follow `[operation]_[shape1]_[shape2]`.
//!
//! # Closest points of two segments
//!
//! `P₁(s) = p₁ + s d₁`, `P₂(t) = p₂ + t d₂`, `s, t ∈ [0, 1]`, `r = p₁ − p₂`,
//! `a = d₁·d₁`, `b = d₁·d₂`, `e = d₂·d₂`, `c = d₁·r`, `f = d₂·r`, `n = d₁ × d₂`. The clamped parametric
//! method (Ericson, *Real-Time Collision Detection*, §5.1.9):
//!
//! 1. `s = clamp(sᵤ)` with the unconstrained (line–line) `sᵤ = (b f − c e)/(a e − b²)`, written as
//!    `sᵤ = n·(d₂ × r)/(n·n)` (the same by Lagrange's identity, but `a e − b² = ‖n‖²` is computed
//!    without cancellation, so near-parallel segments keep full precision);
//! 2. `t = (b s + f)/e`, the foot of `P₁(s)` on line 2; if it leaves `[0, 1]`, `t` is clamped and `s`
//!    is recomputed as the clamped foot of `P₂(t)` on segment 1: `s = clamp((b t − c)/a)`.
//!
//! The distance function is convex, so these steps give its minimiser.
//!
//! # Why the derivatives are exact
//!
//! Every *decision* (which of `s`, `t` is clamped, which end, whether the segments are parallel or
//! degenerate) is taken on real parts (`.re()`); every *value* is computed in `T`. Where the minimiser
//! is unique and no decision is on its boundary, the decisions are constant in a neighbourhood and
//! the selected branch is the closed form of the minimiser there (interior: the line–line solution;
//! clamped: a point–segment or point–point projection); its dual / hyper-dual evaluation is therefore
//! the exact derivative of the distance to every order. At a decision boundary (a parameter
//! reaching 0 or 1) the distance is C¹ (envelope theorem) but not C²: the gradient is exact and the
//! Hessian is the one-sided Hessian of the branch taken.
//!
//! Not differentiable, and what is returned there:
//!
//! * **parallel overlapping segments** (`sin²θ = ‖n‖²/(a e) ≤` [`PARALLEL_EPS`], i.e. `θ ≲ 10⁻¹²`
//!   rad, with overlapping projections): the minimisers form a segment and the distance has a kink in
//!   the tilt. `s = 0` is taken (`p₁`'s foot on segment 2, or the end of segment 2 nearest to it), as in
//!   Ericson; the value is exact for exactly parallel segments and within `θ·max(‖d₁‖, ‖d₂‖)` of it
//!   below the threshold (≤ 10⁻¹² m for metre-long segments), the derivatives are those of that branch
//!   (finite). Parallel segments *offset along their axis* (no overlap) have unique closest points,
//!   two ends, and exact derivatives. Above the threshold the line–line formula is used at any angle:
//!   its error in `sᵤ` is `≈ ε/θ` relative, which moves the distance by `≈ ε‖d₁‖` only, and its
//!   derivatives are the true ones: with interior closest points at a gap `g`, the Hessian grows
//!   like `max(1, g/(θ‖d‖))/(θ‖d‖)` near parallel, as the distance's does (an out-of-plane tilt `φ`
//!   turns the common normal by `φ/θ`); with clamped closest points it stays of order `1/d`;
//! * **degenerate segments** (`‖d‖² ≤` [`DEGENERATE_LEN2`]): treated as the point `p`;
//! * **touching skeletons** (`‖x₁ − x₂‖ = 0`): the distance is a cone there. When both closest points
//!   are interior, the skeleton distance is `|w·n|/‖n‖` (`w = x₁ − x₂`; identically the line–line
//!   distance `|r·n|/‖n‖`), which is computed in that form: it is exact to every order on both sides, and at exactly 0 the `+` side is returned
//!   (a one-sided gradient `±n/‖n‖`, which is in the subdifferential). Otherwise `‖x₁ − x₂‖` is
//!   computed with `sqrt` only above [`CONTACT_EPS`]; below, its real value is returned with zero
//!   derivatives (`0` is in the subdifferential of a cone at its apex).
//!
//! # Squared skeleton distance
//!
//! [`segment_segment_distance2`] and [`point_segment_distance2`] return `‖x₁ − x₂‖²`, which is smooth
//! through contact of the skeletons (no `sqrt`), like [`crate::avoidance::constraint::segment_distance2`] used by
//! the Euclidean obstacle constraint `h = d_p² − d²`. A self-collision constraint written as
//! `h = (r₁ + r₂ + margin)² − d_skel²` needs no special case at contact; one written on the signed
//! surface distance `h = margin − d` has a gradient of unit length (`∇d` is a unit direction per
//! closest point), which keeps the penalty's scale independent of the distance.

use crate::scalar::{Scalar, Vec3, add_scaled, c, cross, dot, sub};

/// Segments with `sin²θ = ‖d₁ × d₂‖²/(‖d₁‖²‖d₂‖²)` at or below this are treated as parallel
/// (`θ ≲ 10⁻¹²` rad).
pub const PARALLEL_EPS: f64 = 1e-24;

/// A segment with `‖b − a‖²` at or below this \[m²\] is treated as the point `a` (length ≤ 10⁻¹² m).
pub const DEGENERATE_LEN2: f64 = 1e-24;

/// Below this distance \[m\] between closest points that are not both interior, the norm is returned
/// with zero derivatives (see the module docs).
pub const CONTACT_EPS: f64 = 1e-12;

/// Which branch of the closest-point computation was taken (decided on real parts).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClosestKind {
    /// Both parameters strictly inside `[0, 1]` by the line–line solution.
    Interior,
    /// At least one parameter clamped to 0 or 1.
    Clamped,
    /// The segments are parallel (within [`PARALLEL_EPS`]); `s` was chosen by projecting `p₁`.
    Parallel,
    /// At least one segment has zero length (within [`DEGENERATE_LEN2`]).
    Degenerate,
}

/// Closest points `P₁(s) = p₁ + s (q₁ − p₁)` and `P₂(t) = p₂ + t (q₂ − p₂)` of two segments.
#[derive(Debug, Clone, Copy)]
pub struct SegmentClosest<T> {
    /// Parameter on segment 1, in `[0, 1]`.
    pub s: T,
    /// Parameter on segment 2, in `[0, 1]`.
    pub t: T,
    /// The branch taken.
    pub kind: ClosestKind,
}

/// `x` clamped to `[0, 1]`, deciding on the real part; returns whether it was clamped.
#[inline]
fn clamp01<T: Scalar>(x: T) -> (T, bool) {
    if x.re() < 0.0 {
        (T::zero(), true)
    } else if x.re() > 1.0 {
        (T::one(), true)
    } else {
        (x, false)
    }
}

/// The parameter `λ ∈ [0, 1]` of the point of segment `[a, b]` closest to `p`:
/// `λ = clamp((p − a)·(b − a)/‖b − a‖²)`, `0` for a degenerate segment.
#[inline]
pub fn point_segment_closest<T: Scalar>(p: &Vec3<T>, a: &Vec3<T>, b: &Vec3<T>) -> T {
    let ab = sub(b, a);
    let abab = dot(&ab, &ab);
    if abab.re() <= DEGENERATE_LEN2 {
        return T::zero();
    }
    clamp01(dot(&sub(p, a), &ab) / abab).0
}

/// Closest points of segments `[p1, q1]` and `[p2, q2]` (see the module docs for the method).
pub fn segment_segment_closest<T: Scalar>(
    p1: &Vec3<T>,
    q1: &Vec3<T>,
    p2: &Vec3<T>,
    q2: &Vec3<T>,
) -> SegmentClosest<T> {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let a = dot(&d1, &d1);
    let e = dot(&d2, &d2);
    let f = dot(&d2, &r);
    let deg1 = a.re() <= DEGENERATE_LEN2;
    let deg2 = e.re() <= DEGENERATE_LEN2;
    if deg1 && deg2 {
        return SegmentClosest { s: T::zero(), t: T::zero(), kind: ClosestKind::Degenerate };
    }
    if deg1 {
        let t = clamp01(f / e).0;
        return SegmentClosest { s: T::zero(), t, kind: ClosestKind::Degenerate };
    }
    let cc = dot(&d1, &r);
    if deg2 {
        let s = clamp01(-cc / a).0;
        return SegmentClosest { s, t: T::zero(), kind: ClosestKind::Degenerate };
    }
    let b = dot(&d1, &d2);
    let n = cross(&d1, &d2);
    let nn = dot(&n, &n);
    let parallel = nn.re() <= PARALLEL_EPS * a.re() * e.re();
    let (mut s, mut clamped) =
        if parallel { (T::zero(), false) } else { clamp01(dot(&n, &cross(&d2, &r)) / nn) };
    let tu = (b * s + f) / e;
    let t = if tu.re() < 0.0 {
        s = clamp01(-cc / a).0;
        clamped = true;
        T::zero()
    } else if tu.re() > 1.0 {
        s = clamp01((b - cc) / a).0;
        clamped = true;
        T::one()
    } else {
        tu
    };
    let kind = if parallel {
        ClosestKind::Parallel
    } else if clamped {
        ClosestKind::Clamped
    } else {
        ClosestKind::Interior
    };
    SegmentClosest { s, t, kind }
}

/// `‖w‖`, with `sqrt` only above [`CONTACT_EPS`]; below, the real value with zero derivatives.
#[inline]
fn norm_away_from_contact<T: Scalar>(w: &Vec3<T>) -> T {
    let w2 = dot(w, w);
    if w2.re() > CONTACT_EPS * CONTACT_EPS { w2.sqrt() } else { c(w2.re().sqrt()) }
}

/// The skeleton distance `‖P₁(s) − P₂(t)‖` and its square for a [`SegmentClosest`].
fn skeleton<T: Scalar>(
    p1: &Vec3<T>,
    q1: &Vec3<T>,
    p2: &Vec3<T>,
    q2: &Vec3<T>,
    cl: &SegmentClosest<T>,
) -> (T, T) {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let x1 = add_scaled(p1, cl.s, &d1);
    let x2 = add_scaled(p2, cl.t, &d2);
    let w = sub(&x1, &x2);
    if cl.kind == ClosestKind::Interior {
        // The signed line–line distance w·n/‖n‖ (‖n‖ > 0 here), identically r·n/‖n‖ since
        // d₁·n ≡ d₂·n ≡ 0: smooth through contact on each side. Projecting w (not r) keeps the
        // rounding error of n̂ (≈ ε/θ) multiplied by ‖w‖ instead of ‖r‖, and removes the in-plane
        // error of s, t to first order.
        let n = cross(&d1, &d2);
        let sd = dot(&w, &n) / dot(&n, &n).sqrt();
        let d = if sd.re() < 0.0 { -sd } else { sd };
        return (d, sd * sd);
    }
    (norm_away_from_contact(&w), dot(&w, &w))
}

/// Squared distance `‖x₁ − x₂‖²` \[m²\] between segments `[p1, q1]` and `[p2, q2]`: smooth through
/// contact of the segments (see the module docs).
pub fn segment_segment_distance2<T: Scalar>(p1: &Vec3<T>, q1: &Vec3<T>, p2: &Vec3<T>, q2: &Vec3<T>) -> T {
    let cl = segment_segment_closest(p1, q1, p2, q2);
    skeleton(p1, q1, p2, q2, &cl).1
}

/// Distance `‖x₁ − x₂‖` \[m\] between segments `[p1, q1]` and `[p2, q2]`.
pub fn segment_segment_distance<T: Scalar>(p1: &Vec3<T>, q1: &Vec3<T>, p2: &Vec3<T>, q2: &Vec3<T>) -> T {
    let cl = segment_segment_closest(p1, q1, p2, q2);
    skeleton(p1, q1, p2, q2, &cl).0
}

/// Squared distance \[m²\] from `p` to segment `[a, b]`: `‖a + λ(b − a) − p‖²` with
/// `λ =` [`point_segment_closest`].
pub fn point_segment_distance2<T: Scalar>(p: &Vec3<T>, a: &Vec3<T>, b: &Vec3<T>) -> T {
    let lambda = point_segment_closest(p, a, b);
    let w = sub(&add_scaled(a, lambda, &sub(b, a)), p);
    dot(&w, &w)
}

/// Signed distance \[m\] between the surfaces of spheres `(c1, r1)` and `(c2, r2)`:
/// `‖c₁ − c₂‖ − r₁ − r₂`.
pub fn sphere_sphere<T: Scalar>(c1: &Vec3<T>, r1: f64, c2: &Vec3<T>, r2: f64) -> T {
    norm_away_from_contact(&sub(c1, c2)) - c::<T>(r1 + r2)
}

/// Signed distance \[m\] between the surfaces of sphere `(c0, rs)` and capsule `([a, b], rc)`:
/// `‖a + λ(b − a) − c₀‖ − r_s − r_c`, `λ =` [`point_segment_closest`].
pub fn sphere_capsule<T: Scalar>(c0: &Vec3<T>, rs: f64, a: &Vec3<T>, b: &Vec3<T>, rc: f64) -> T {
    let lambda = point_segment_closest(c0, a, b);
    let w = sub(&add_scaled(a, lambda, &sub(b, a)), c0);
    norm_away_from_contact(&w) - c::<T>(rs + rc)
}

/// Signed distance \[m\] between the surfaces of capsules `([a1, b1], r1)` and `([a2, b2], r2)`:
/// `‖x₁ − x₂‖ − r₁ − r₂` with the closest points of [`segment_segment_closest`].
pub fn capsule_capsule<T: Scalar>(
    a1: &Vec3<T>,
    b1: &Vec3<T>,
    r1: f64,
    a2: &Vec3<T>,
    b2: &Vec3<T>,
    r2: f64,
) -> T {
    segment_segment_distance(a1, b1, a2, b2) - c::<T>(r1 + r2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn crossing_segments_touch() {
        let d = segment_segment_distance(
            &[-1.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[0.0, -1.0, 0.5],
            &[0.0, 1.0, 0.5],
        );
        assert_abs_diff_eq!(d, 0.5, epsilon = 1e-15);
        let d = capsule_capsule(
            &[-1.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            0.1,
            &[2.0, 0.0, 0.0],
            &[3.0, 0.0, 0.0],
            0.2,
        );
        assert_abs_diff_eq!(d, 0.7, epsilon = 1e-15);
    }
}
