//! Exact Euclidean distances between link capsules and convex superquadrics, through a parry
//! [`SupportMap`].
//!
//! # The support map
//!
//! For a convex solid `K = {x : S(x) ≤ 0}` the support point in direction `d` is
//! `x_K(d) = argmax_{x ∈ K} d·x`, and the support function is `h_K(d) = d·x_K(d)`. Every convex form of
//! [`Superquadric`] falls in one of two families.
//!
//! **Separable forms** (ellipsoid, sphere, even, cylindrical, general, and the planar ellipse,
//! circle and super-ellipse): `S = Σᵢ |xᵢ/aᵢ|^{pᵢ} − 1` over some coordinates `i` (with `pᵢ = 2nᵢ`; the
//! cylindrical form is `(x/r)² + (y/r)² + (z/h)^{2n}`, separable with `a_x = a_y = r`). With
//! `uᵢ = xᵢ/aᵢ` and `cᵢ = aᵢ|dᵢ|` the problem is `max Σ cᵢuᵢ` subject to `Σ uᵢ^{pᵢ} = 1`, `uᵢ ≥ 0`
//! (the sign of `xᵢ` is that of `dᵢ`). Lagrange: `cᵢ = λ pᵢ uᵢ^{pᵢ−1}`, so
//! `uᵢ = (cᵢ t / pᵢ)^{1/(pᵢ−1)}` with `t = 1/λ` fixed by the constraint
//! `g(t) = Σᵢ (cᵢ t/pᵢ)^{qᵢ} = 1`, `qᵢ = pᵢ/(pᵢ − 1)`.
//!
//! * Equal exponents `p` (all forms but cylindrical and general): Hölder's inequality is tight, and
//!   in closed form `h = ‖c‖_q`, `uᵢ = cᵢ^{q−1} / ‖c‖_q^{q−1} = ĉᵢ^{1/(p−1)} / (Σ ĉⱼ^q)^{1/p}` with
//!   `ĉ = c / max c` (the scaling avoids overflow for `p` up to 128). For `p = 2`:
//!   `x = (a₁²d₁, a₂²d₂, a₃²d₃)/‖(a₁d₁, a₂d₂, a₃d₃)‖`.
//! * Mixed exponents: `g` is increasing from `g(0) = 0`, and its root lies in `[t₀/3, t₀]` with
//!   `t₀ = minᵢ pᵢ/cᵢ` (at `t₀` one term is already 1; at `t₀/3` every term is `≤ 3^{−qᵢ} ≤ 1/3`). It is
//!   found by 100 bisection steps on `ln t` (to the last bit), so `S(x_K) = O(ε)`.
//!
//! Planar forms are prisms along local `z` of half-height [`PLANAR_HALF_HEIGHT`], as
//! [`super::TrueShape::circle`]: the support point adds `z = PLANAR_HALF_HEIGHT·sign(d_z)`.
//!
//! **Tapered forms** (trapezoid, pyramid, cone, planar trapezoid) are stacks of slices along a
//! coordinate `t ∈ [−L, L]` (`x` for the trapezoids, `z` for the pyramid and the cone). The slice at
//! `t` is a separable shape with one exponent `p_s` and semi-axes `r(t)·wⱼ(t)`, where
//! `wⱼ(t) = mⱼ t + dⱼ` (a constant semi-axis has `mⱼ = 0`) and `r(t) = (1 − |t/L|^{p_t})^{1/p_s}`
//! (`p_s = p_t = 2n` except for the cone, `p_s = 2`). Hence
//! `h_K(d) = max_{t ∈ [−L, L]} φ(t)`, `φ(t) = d_t t + r(t) ‖(wⱼ(t) |dⱼ|)ⱼ‖_{q_s}` (Hölder in the slice).
//! `φ` is concave when `K` is convex (the restricted support of a convex body along a family of
//! parallel slices is concave), so its maximum is found by sampling 33 points and a golden-section
//! search on the bracket around the best sample until it is narrower than `1e−13·L`. Accuracy: the
//! support point lies exactly on `S = 0` (it is built on the slice surface), and `h_K` is within
//! `O(φ''·(1e−13 L)²)`, i.e. at the rounding level, of the true value; the support *point* is within
//! about `1e−8 L` of the true maximiser along `t` when `φ` is flat at its maximum (which does not
//! affect distances to first order).
//!
//! # Signed distance
//!
//! For convex sets `A` (the capsule's core segment `[a, b]`) and `K`, the signed distance is
//! `δ = max_{‖n‖ = 1} G(n)`, `G(n) = min(n·a, n·b) − h_K(n)`: the separation along the best axis when
//! they are apart, and minus the penetration depth when they overlap (`−min_n h_{K ⊕ (−A)}(n)`).
//! Every evaluated `G(n)` is a lower bound of `δ`.
//!
//! * **Apart**: parry's GJK (on our support map) gives an upper bound (the length of an actual point
//!   pair), and the direction `n₀` between its closest points.
//!   `G` is then maximised near `n₀` in the gnomonic chart `n ∝ n₀ + u e₁ + v e₂`: great circles are
//!   lines in that chart, and the superlevel sets `{G ≥ τ} (τ > 0)` are convex cones, so
//!   `F(u, v) = G(n)` is quasi-concave and nested golden-section searches (over `u` of the maximum
//!   over `v`) converge to its maximum, also at the kink of `min(n·a, n·b)` (closest point inside the
//!   segment). The result is a lower bound accurate to rounding (about 1e-12 m in tests), while
//!   GJK's value on these curved shapes was observed up to 3e-5 relative too large. Should the local
//!   maximum stay below GJK's value by more than 1e-3 relative, the global search below is run too;
//!   the result is the best lower bound, capped by GJK's upper bound.
//! * **Overlapping** (GJK reports an intersection): `G` is maximised over the whole sphere: 256
//!   Fibonacci directions, then the same local search from the 4 best. This is a local search on a
//!   non-concave problem, so the value is only guaranteed to be a **lower bound** of `δ` (it can
//!   overestimate the depth, never underestimate it); it is exact for the sphere and ellipsoid cases
//!   tested, and always `≤ 0`.
//!
//! Cost: a few thousand support evaluations per query (closed form for separable shapes, about 100
//! slice evaluations for tapered ones): tens of µs to a few ms. Meant for checks, not inner loops.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::details::closest_points_support_map_support_map_with_params;
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{Segment, SupportMap};

use super::{Capsule, PLANAR_HALF_HEIGHT, Placement, array, cross, dot, norm, vector};
use crate::avoidance::obstacle::superquadric::{MAX_EXPONENT_N, Superquadric};
use crate::{Error, Result};

/// One term `|x_axis / a|^p` of a separable surface function.
#[derive(Debug, Clone, Copy)]
struct Term {
    axis: usize,
    a: f64,
    p: f64,
}

/// One slice coordinate of a tapered form, semi-axis `r(t)·(m t + d)`.
#[derive(Debug, Clone, Copy)]
struct SliceAxis {
    axis: usize,
    m: f64,
    d: f64,
}

#[derive(Debug, Clone)]
enum Form {
    /// `Σ |xᵢ/aᵢ|^{pᵢ} ≤ 1`; `equal` when every `pᵢ` is the same.
    Separable { terms: Vec<Term>, equal: bool },
    /// Slices along `t = x[t_axis] ∈ [−l, l]`.
    Tapered { t_axis: usize, l: f64, p_t: f64, slice: Vec<SliceAxis>, p_s: f64 },
}

/// A convex [`Superquadric`] as a parry support map, ready for exact distance queries (see the
/// [module documentation](self) for the mathematics and the accuracy).
#[derive(Debug, Clone)]
pub struct SuperquadricShape {
    shape: Superquadric,
    form: Form,
    /// Half-height of the prism along local `z` for planar forms.
    extrude: Option<f64>,
}

fn power(n: u32) -> f64 {
    (2 * n.min(MAX_EXPONENT_N)) as f64
}

impl SuperquadricShape {
    /// Validates `shape` and builds its support map. Errors: invalid parameters (see
    /// [`Superquadric::validate`]) or a non-convex shape ([`Superquadric::is_convex`] false), for which
    /// support-map distances would be wrong.
    pub fn new(shape: &Superquadric) -> Result<Self> {
        shape.validate()?;
        if !shape.is_convex() {
            return Err(Error::parameter(
                format!("{} taper", shape.kind()),
                format!("{shape:?}"),
                "a convex superquadric (support-map distances need convexity; reduce the taper slope, see Superquadric::is_convex)",
            ));
        }
        let t = |axis: usize, a: f64, p: f64| Term { axis, a, p };
        let sep = |terms: Vec<Term>| {
            let equal = terms.iter().all(|x| x.p == terms[0].p);
            Form::Separable { terms, equal }
        };
        let planar = Some(PLANAR_HALF_HEIGHT);
        let (form, extrude) = match *shape {
            Superquadric::Ellipsoid { a, b, c } => {
                (sep(vec![t(0, a, 2.0), t(1, b, 2.0), t(2, c, 2.0)]), None)
            }
            Superquadric::Sphere { r } => (sep(vec![t(0, r, 2.0), t(1, r, 2.0), t(2, r, 2.0)]), None),
            Superquadric::Even { a, b, c, n } => {
                let p = power(n);
                (sep(vec![t(0, a, p), t(1, b, p), t(2, c, p)]), None)
            }
            Superquadric::Cylindrical { r, h, n } => {
                (sep(vec![t(0, r, 2.0), t(1, r, 2.0), t(2, h, power(n))]), None)
            }
            Superquadric::General { a, b, c, l, m, n } => {
                (sep(vec![t(0, a, power(l)), t(1, b, power(m)), t(2, c, power(n))]), None)
            }
            Superquadric::Ellipse { a, b } => (sep(vec![t(0, a, 2.0), t(1, b, 2.0)]), planar),
            Superquadric::Circle { r } => (sep(vec![t(0, r, 2.0), t(1, r, 2.0)]), planar),
            Superquadric::SuperEllipse { a, b, n } => {
                let p = power(n);
                (sep(vec![t(0, a, p), t(1, b, p)]), planar)
            }
            Superquadric::Trapezoid { a, m, d, c, n } => {
                let p = power(n);
                let slice = vec![SliceAxis { axis: 1, m, d }, SliceAxis { axis: 2, m: 0.0, d: c }];
                (Form::Tapered { t_axis: 0, l: a, p_t: p, slice, p_s: p }, None)
            }
            Superquadric::Trapezoid2d { a, m, d, n } => {
                let p = power(n);
                (
                    Form::Tapered {
                        t_axis: 0,
                        l: a,
                        p_t: p,
                        slice: vec![SliceAxis { axis: 1, m, d }],
                        p_s: p,
                    },
                    planar,
                )
            }
            Superquadric::Pyramid { m1, d1, m2, d2, c, n } => {
                let p = power(n);
                let slice = vec![SliceAxis { axis: 0, m: m1, d: d1 }, SliceAxis { axis: 1, m: m2, d: d2 }];
                (Form::Tapered { t_axis: 2, l: c, p_t: p, slice, p_s: p }, None)
            }
            Superquadric::Cone { m, d, c, n } => {
                let slice = vec![SliceAxis { axis: 0, m, d }, SliceAxis { axis: 1, m, d }];
                (Form::Tapered { t_axis: 2, l: c, p_t: power(n), slice, p_s: 2.0 }, None)
            }
        };
        Ok(SuperquadricShape { shape: *shape, form, extrude })
    }

    /// The superquadric this support map was built from.
    pub fn superquadric(&self) -> &Superquadric {
        &self.shape
    }

    /// The support point `argmax_{S(x) ≤ 0} d·x` in the obstacle frame \[m\] (any point of the solid
    /// for `d = 0`). Planar forms are prisms of half-height [`PLANAR_HALF_HEIGHT`] along `z`.
    pub fn support_point(&self, d: [f64; 3]) -> [f64; 3] {
        let mut x = [0.0; 3];
        match &self.form {
            Form::Separable { terms, equal } => {
                let mut c = [0.0; 3];
                for (k, term) in terms.iter().enumerate() {
                    c[k] = term.a * d[term.axis].abs();
                }
                let c = &c[..terms.len()];
                let mut u = [0.0; 3];
                if *equal {
                    holder(c, terms[0].p, &mut u);
                } else {
                    mixed(c, terms, &mut u);
                }
                for (k, term) in terms.iter().enumerate() {
                    x[term.axis] = term.a * u[k] * sign(d[term.axis]);
                }
            }
            Form::Tapered { t_axis, l, p_t, slice, p_s } => {
                let t = self.best_slice(d, *t_axis, *l, *p_t, slice, *p_s);
                let r = slice_scale(t, *l, *p_t, *p_s);
                let mut c = [0.0; 2];
                let mut w = [0.0; 2];
                for (k, s) in slice.iter().enumerate() {
                    w[k] = s.m * t + s.d;
                    c[k] = w[k] * d[s.axis].abs();
                }
                let mut u = [0.0; 3];
                holder(&c[..slice.len()], *p_s, &mut u);
                x[*t_axis] = t;
                for (k, s) in slice.iter().enumerate() {
                    x[s.axis] = r * w[k] * u[k] * sign(d[s.axis]);
                }
            }
        }
        if let Some(hz) = self.extrude {
            x[2] = hz * sign(d[2]);
        }
        x
    }

    /// The support function `h(d) = max_{S(x) ≤ 0} d·x` \[m·|d|\].
    pub fn support_value(&self, d: [f64; 3]) -> f64 {
        dot(d, self.support_point(d))
    }

    /// `argmax φ(t)` of the tapered forms (module documentation).
    fn best_slice(&self, d: [f64; 3], t_axis: usize, l: f64, p_t: f64, slice: &[SliceAxis], p_s: f64) -> f64 {
        let q = p_s / (p_s - 1.0);
        let phi = |t: f64| {
            let r = slice_scale(t, l, p_t, p_s);
            let mut c = [0.0; 2];
            for (k, s) in slice.iter().enumerate() {
                c[k] = (s.m * t + s.d) * d[s.axis].abs();
            }
            d[t_axis] * t + r * q_norm(&c[..slice.len()], q)
        };
        const N: usize = 32;
        let step = 2.0 * l / N as f64;
        let at = |k: usize| if k == N { l } else { -l + k as f64 * step };
        let (mut best_k, mut best_v) = (0, f64::NEG_INFINITY);
        for k in 0..=N {
            let v = phi(at(k));
            if v > best_v {
                best_k = k;
                best_v = v;
            }
        }
        let lo = at(best_k.saturating_sub(1));
        let hi = at((best_k + 1).min(N));
        let (t, v) = golden_max(&phi, lo, hi, 1e-13 * l);
        if v > best_v { t } else { at(best_k) }
    }

    /// `G(n) = min(n·a, n·b) − h(n)` (segment `a`–`b` in the obstacle frame, `n` any non-zero vector;
    /// `G` is positively homogeneous).
    fn separation(&self, a: [f64; 3], b: [f64; 3], n: [f64; 3]) -> f64 {
        dot(n, a).min(dot(n, b)) - self.support_value(n)
    }

    /// Signed distance \[m\] between `capsule` (base frame) and the superquadric placed by `placement`
    /// (`p_base = R·p_local + t`): the Euclidean distance when apart, a lower bound of minus the
    /// penetration depth when overlapping (see the [module documentation](self)).
    pub fn signed_distance(&self, placement: &Placement, capsule: &Capsule) -> f64 {
        let a = placement.local_of(capsule.a);
        let b = placement.local_of(capsule.b);
        self.segment_signed_distance(a, b) - capsule.radius
    }

    /// Signed distance between the segment `a`–`b` (obstacle frame) and the solid.
    pub(super) fn segment_signed_distance(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        let segment = Segment::new(vector(a), vector(b));
        let gjk = closest_points_support_map_support_map_with_params(
            &Pose::IDENTITY,
            &segment,
            self,
            f64::MAX,
            &mut VoronoiSimplex::new(),
            None,
        );
        let g = |n: [f64; 3]| self.separation(a, b, n);
        // Overlapping, or GJK failure: the best axis over the whole sphere.
        let global = || {
            let mut samples: Vec<(f64, [f64; 3])> = fibonacci(256).into_iter().map(|n| (g(n), n)).collect();
            samples.sort_by(|x, y| y.0.total_cmp(&x.0));
            let mut best = samples.first().map_or(f64::NEG_INFINITY, |s| s.0);
            for (_, n) in samples.iter().take(4) {
                best = best.max(local_max(&g, *n, 0.25));
            }
            best
        };
        if let GJKResult::ClosestPoints(p_seg, p_k, _) = gjk {
            let diff = sub3(array(p_seg), array(p_k));
            let upper = norm(diff);
            if upper > 0.0 && upper.is_finite() {
                let n0 = [diff[0] / upper, diff[1] / upper, diff[2] / upper];
                // Lower bounds; GJK's `upper` is an upper bound (observed up to ~3e-5 relative above).
                let mut lower = local_max(&g, n0, 0.05).max(g(n0));
                if lower < upper * (1.0 - 1e-3) {
                    lower = lower.max(global());
                }
                return lower.min(upper);
            }
        }
        let best = global();
        if matches!(gjk, GJKResult::Intersection) { best.min(0.0) } else { best }
    }
}

impl SupportMap for SuperquadricShape {
    fn local_support_point(&self, dir: Vector) -> Vector {
        vector(self.support_point(array(dir)))
    }
}

/// Signed distance \[m\] between `capsule` (base frame) and the convex superquadric `shape` placed by
/// `placement`: positive separation, or (a lower bound of) minus the penetration depth. Builds the
/// support map on every call; use [`SuperquadricShape::signed_distance`] in loops. Errors for invalid
/// or non-convex shapes, an invalid placement, or a non-finite or negative-radius capsule.
pub fn superquadric_distance(shape: &Superquadric, placement: &Placement, capsule: &Capsule) -> Result<f64> {
    let exact = SuperquadricShape::new(shape)?;
    placement.validate()?;
    crate::error::check_finite("capsule a", &capsule.a)?;
    crate::error::check_finite("capsule b", &capsule.b)?;
    if !(capsule.radius.is_finite() && capsule.radius >= 0.0) {
        return Err(Error::parameter("capsule radius", capsule.radius, "a finite radius ≥ 0 [m]"));
    }
    Ok(exact.signed_distance(placement, capsule))
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `r(t) = (1 − |t/l|^{p_t})^{1/p_s}` (0 outside `[−l, l]`).
fn slice_scale(t: f64, l: f64, p_t: f64, p_s: f64) -> f64 {
    let rest = 1.0 - (t / l).abs().powf(p_t);
    if rest > 0.0 { rest.powf(1.0 / p_s) } else { 0.0 }
}

/// `‖c‖_q` for `c ≥ 0`, scaled to avoid overflow.
fn q_norm(c: &[f64], q: f64) -> f64 {
    let cmax = c.iter().copied().fold(0.0, f64::max);
    if cmax <= 0.0 {
        return 0.0;
    }
    cmax * c.iter().map(|ci| (ci / cmax).powf(q)).sum::<f64>().powf(1.0 / q)
}

/// Hölder maximiser of `Σ cᵢuᵢ` over `Σ uᵢ^p = 1`, `u ≥ 0` (all zeros when `c = 0`).
fn holder(c: &[f64], p: f64, u: &mut [f64; 3]) {
    let cmax = c.iter().copied().fold(0.0, f64::max);
    if cmax <= 0.0 {
        return;
    }
    let q = p / (p - 1.0);
    let s: f64 = c.iter().map(|ci| (ci / cmax).powf(q)).sum();
    let scale = s.powf(1.0 / p);
    for (k, ci) in c.iter().enumerate() {
        u[k] = (ci / cmax).powf(1.0 / (p - 1.0)) / scale;
    }
}

/// Maximiser of `Σ cᵢuᵢ` over `Σ uᵢ^{pᵢ} = 1`, `u ≥ 0`, mixed exponents (module documentation).
fn mixed(c: &[f64], terms: &[Term], u: &mut [f64; 3]) {
    let t0 = c
        .iter()
        .zip(terms)
        .filter(|(ci, _)| **ci > 0.0)
        .map(|(ci, t)| t.p / ci)
        .fold(f64::INFINITY, f64::min);
    if !t0.is_finite() {
        return;
    }
    let g = |t: f64| -> f64 {
        c.iter().zip(terms).map(|(ci, term)| (ci * t / term.p).powf(term.p / (term.p - 1.0))).sum()
    };
    let (mut lo, mut hi) = ((t0 / 3.0).ln(), t0.ln());
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid.exp()) > 1.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let t = (0.5 * (lo + hi)).exp();
    for (k, (ci, term)) in c.iter().zip(terms).enumerate() {
        u[k] = (ci * t / term.p).powf(1.0 / (term.p - 1.0)).min(1.0);
    }
}

/// Golden-section maximisation on `[lo, hi]` until narrower than `tol`: `(argmax, max)` among the
/// probed points.
fn golden_max(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> (f64, f64) {
    let r = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    let mut best = if f1 >= f2 { (x1, f1) } else { (x2, f2) };
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        if f1 > f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
            if f1 > best.1 {
                best = (x1, f1);
            }
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
            if f2 > best.1 {
                best = (x2, f2);
            }
        }
    }
    best
}

/// Maximum of `g` over unit vectors near `n0`, in the gnomonic chart `n ∝ n0 + u e1 + v e2`,
/// `|u|, |v| ≤ width`, by nested golden-section searches; re-centred (up to 4 times) when the
/// maximiser lies on the edge of the chart window.
fn local_max(g: &dyn Fn([f64; 3]) -> f64, n0: [f64; 3], width: f64) -> f64 {
    let mut centre = n0;
    let mut best = g(n0);
    for _ in 0..4 {
        let helper = if centre[0].abs() < 0.6 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
        let e1 = unit(cross(centre, helper));
        let e2 = cross(centre, e1);
        let at = |u: f64, v: f64| {
            unit([
                centre[0] + u * e1[0] + v * e2[0],
                centre[1] + u * e1[1] + v * e2[1],
                centre[2] + u * e1[2] + v * e2[2],
            ])
        };
        let tol = 1e-11 * width;
        let inner = |u: f64| golden_max(&|v| g(at(u, v)), -width, width, tol);
        let (u, _) = golden_max(&|u| inner(u).1, -width, width, tol);
        let (v, val) = inner(u);
        best = best.max(val);
        centre = at(u, v);
        if u.abs() < 0.98 * width && v.abs() < 0.98 * width {
            break;
        }
    }
    best
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = norm(v);
    [v[0] / l, v[1] / l, v[2] / l]
}

/// `n` quasi-uniform unit vectors (Fibonacci sphere).
fn fibonacci(n: usize) -> Vec<[f64; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let (s, c) = (golden * i as f64).sin_cos();
            [r * c, r * s, z]
        })
        .collect()
}
