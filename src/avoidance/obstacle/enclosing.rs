//! The certified enclosing fit behind the guaranteed margin
//! ([`crate::avoidance::constraint::MarginMode::Guaranteed`]): a superquadric `S'` of the obstacle's own form and
//! exponents whose solid contains the `ds`-offset of the obstacle's solid, so that `S'(X) ≥ 0` implies
//! Euclidean clearance `≥ ds` \[m\].
//!
//! Frames and units: everything is in the obstacle frame (metres); normals `n` are unit vectors of
//! that frame; planar forms work in the plane `z = 0` (normals `n_z = 0`, the solids are prisms along
//! `z`). The scale `k` is dimensionless.
//!
//! # Derivation
//!
//! Let `T` be the solid to enclose (a true shape, or the superquadric's own solid `S ≤ 0`),
//! `O = T ⊕ B(ds)` its offset, and `B = S.inflated(ds)` the base solid. The fit is `k·B`, the base
//! scaled about the origin (`S'(X) = S_B(X/k)`, [`Superquadric::scaled`]), and `O ⊆ k·B` iff
//! `k ≥ k* = max_O γ_B` with the gauge `γ_B` ([`Superquadric::gauge`]). Two certified ways to bound
//! `k*` from above are used, each a best-first branch-and-bound over angle cells that stops when
//! the largest cell bound is within [`ENCLOSING_TOLERANCE`] (relative) of the largest sampled value
//! (`lower`, itself a valid lower bound on `k*`) or [`ENCLOSING_MAX_EVALUATIONS`] is spent; the
//! largest remaining cell bound is `bound ≥ k*`, and the fitted `k = bound · (1 + ENCLOSING_SAFETY)`.
//!
//! **True shapes (primal).** `γ_B` is convex, so its maximum over `O = conv(ext T) ⊕ B(ds)` is
//! attained on `{e + ds·u : e ∈ ext T, |u| = 1}`: the corner spheres (circles) of a box, the rim
//! circles of a cylinder, rim and apex of a cone, the vertices of a polyhedron, the surface of a
//! ball. These sets are parametrised by angles `p` with Lipschitz weights `wᵢ`
//! (`|X(p) − X(p')| ≤ Σ wᵢ |pᵢ − p'ᵢ|`: `ds` per sphere angle, the rim radius per rim angle), and
//! `γ_B` is `1/ρ`-Lipschitz (`ρ` = [`Superquadric::inradius_bound`] of `B`), so on a cell of centre
//! `c` and widths `Δᵢ`, `γ_B ≤ γ_B(X(c)) + Σ wᵢ Δᵢ / (2ρ)`.
//!
//! **The superquadric itself (dual).** With support functions `h_A(n) = max_{x∈A} n·x` of the convex
//! solids (both contain the origin),
//!
//! ```text
//! O ⊆ k·B  ⇔  h_T(n) + ds ≤ k·h_B(n) for every unit n  ⇔  k ≥ k* = max_|n|=1 (h_T(n) + ds) / h_B(n),
//! ```
//!
//! a maximum over the sphere of normals (the circle for planar forms) parametrised by
//! `n(θ, φ) = (sin θ cos φ, sin θ sin φ, cos θ)` (planar: `n(φ)`). A support function is
//! `R`-Lipschitz in `n` (`R` the circumradius about the origin), and
//! `|n(p) − n(c)| ≤ |θ − θ_c| + |φ − φ_c|`, so on a cell of centre `c` and half-widths summing to
//! `δ`: `ratio ≤ (h_T(n_c) + ds + R_T δ) / (h_B(n_c) − R_B δ)` when the denominator is positive.
//! Support values come from the support map ([`SuperquadricShape::support_value`]: closed form for
//! the untapered forms, a concave one-dimensional maximisation for the tapered ones). Only two angles
//! (one when planar) are searched, against four for a primal search over the curved surface, which
//! makes the fit tight for ellipses, ellipsoids and cone frustums.
//!
//! Closed forms: sphere/circle around a ball/disc (or itself) `k = (R + ds)/(r + ds)`; `ds = 0`
//! around itself: `k = 1`. Points of the open offset have `S' < 0` strictly.

use std::collections::BinaryHeap;

use crate::avoidance::clearance::{SuperquadricShape, TrueShape};
use crate::avoidance::obstacle::superquadric::Superquadric;
use crate::error::{Error, Result};

/// Relative safety factor applied on top of the certified bound of [`Superquadric::enclosing_offset`]
/// (covers rounding in the support functions): the fitted scale is `bound · (1 + 1e-6)`.
pub const ENCLOSING_SAFETY: f64 = 1e-6;

/// Relative gap `bound / lower − 1` at which the branch-and-bound of
/// [`Superquadric::enclosing_offset`] stops.
pub const ENCLOSING_TOLERANCE: f64 = 1e-5;

/// Evaluation budget (gauge values, or pairs of support values) of the branch-and-bound of
/// [`Superquadric::enclosing_offset`]. When it runs out the bound is still valid, only less tight
/// (see [`EnclosingFit::gap`]).
pub const ENCLOSING_MAX_EVALUATIONS: usize = 400_000;

/// The solid to be enclosed, with its offset, by [`Superquadric::enclosing_offset`].
#[derive(Debug, Clone, Copy)]
pub enum Enclosed<'a> {
    /// A true shape (box, cylinder, cone, ball, polyhedron) in the obstacle frame.
    Exact(&'a TrueShape),
    /// The solid `S ≤ 0` of the superquadric itself (for shapes without a separate true shape).
    Itself,
}

/// The result of [`Superquadric::enclosing_offset`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnclosingFit {
    /// The fitted superquadric `S'`: `base.scaled(scale)` with `base = shape.inflated(ds)`.
    pub shape: Superquadric,
    /// The scale `k` applied to every length of the inflated shape (`bound · (1 + ENCLOSING_SAFETY)`).
    pub scale: f64,
    /// The largest ratio `(h_T(n) + ds) / h_B(n)` found at a sampled normal: no valid scale is below it.
    pub lower: f64,
    /// The certified upper bound on that ratio over all normals.
    pub bound: f64,
    /// Support-function pairs evaluated.
    pub evaluations: usize,
}

impl EnclosingFit {
    /// `bound / lower − 1`: how much larger than necessary the certified scale can be (relative).
    pub fn gap(&self) -> f64 {
        self.bound / self.lower - 1.0
    }
}

impl Superquadric {
    /// Fits a superquadric of the same form and exponents that **encloses the `ds`-offset** of a solid,
    /// with a certified bound: `S' = base.scaled(k)`, `base = self.inflated(ds)`, and every point `X`
    /// with `S'(X) ≥ 0` is at Euclidean distance `≥ ds` from the solid (for planar forms: in the plane,
    /// for the solid projected on it, i.e. for the prism). See the [module documentation](self) for
    /// the derivation.
    ///
    /// Requires a convex superquadric ([`Self::is_convex`]); errors otherwise, or for invalid `ds` or
    /// true shape.
    pub fn enclosing_offset(&self, enclosed: Enclosed<'_>, ds: f64) -> Result<EnclosingFit> {
        self.validate()?;
        if !self.is_convex() {
            return Err(Error::parameter(
                format!("{}: shape", self.kind()),
                "a non-convex taper",
                "a convex superquadric for the guaranteed margin",
            ));
        }
        let base = self.inflated(ds)?;
        if let Enclosed::Exact(t) = enclosed {
            t.validate()?;
        }
        let finish = |lower: f64, bound: f64, evaluations: usize| -> Result<EnclosingFit> {
            let scale = bound * (1.0 + ENCLOSING_SAFETY);
            Ok(EnclosingFit { shape: base.scaled(scale)?, scale, lower, bound, evaluations })
        };
        // Closed forms.
        let round_true = match (enclosed, self) {
            (Enclosed::Itself, Superquadric::Sphere { r } | Superquadric::Circle { r }) => Some(*r),
            (Enclosed::Exact(TrueShape::Ball { radius }), Superquadric::Sphere { .. }) => Some(*radius),
            (Enclosed::Exact(TrueShape::Ball { radius }), Superquadric::Circle { .. }) => Some(*radius),
            (Enclosed::Exact(TrueShape::Cylinder { radius, .. }), Superquadric::Circle { .. }) => {
                Some(*radius)
            }
            _ => None,
        };
        if let (Some(rt), Superquadric::Sphere { r } | Superquadric::Circle { r }) = (round_true, base) {
            let k = (rt + ds) / r;
            return finish(k, k, 0);
        }
        if ds == 0.0 && matches!(enclosed, Enclosed::Itself) {
            return finish(1.0, 1.0, 0);
        }
        let planar = self.is_planar();
        let (lower, bound, evaluations) = match enclosed {
            Enclosed::Exact(t) => extreme_points(&base, planar, t, ds),
            Enclosed::Itself => {
                let base_map = SuperquadricShape::new(&base)?;
                let own_map = SuperquadricShape::new(self)?;
                let radius = |h: [f64; 3]| if planar { h[0].hypot(h[1]) } else { norm(h) };
                Ratio {
                    planar,
                    ds,
                    r_t: radius(self.half_extents()),
                    r_b: radius(base.half_extents()),
                    support_t: &|n| own_map.support_value(n),
                    support_b: &|n| base_map.support_value(n),
                }
                .maximise()
            }
        };
        finish(lower, bound, evaluations)
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The maximisation of `(h_T(n) + ds) / h_B(n)` over unit normals.
struct Ratio<'a> {
    planar: bool,
    ds: f64,
    /// Lipschitz constants (circumradii) of `h_T` and `h_B` \[m\].
    r_t: f64,
    r_b: f64,
    support_t: &'a dyn Fn([f64; 3]) -> f64,
    support_b: &'a dyn Fn([f64; 3]) -> f64,
}

/// A branch-and-bound cell with the upper bound it is ranked by (max-heap on `ub`).
struct Ranked<C> {
    ub: f64,
    cell: C,
}

impl<C> PartialEq for Ranked<C> {
    fn eq(&self, o: &Self) -> bool {
        self.ub.total_cmp(&o.ub).is_eq()
    }
}
impl<C> Eq for Ranked<C> {}
impl<C> PartialOrd for Ranked<C> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl<C> Ord for Ranked<C> {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.ub.total_cmp(&o.ub)
    }
}

/// A parameter cell of the dual search (`[lo, hi]` per angle; planar cells use only the first).
#[derive(Clone, Copy)]
struct Cell {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Ratio<'_> {
    fn dims(&self) -> usize {
        if self.planar { 1 } else { 2 }
    }

    /// The normal at angles `p` (planar: `p[0] = φ`; otherwise `p = (θ, φ)`).
    fn normal(&self, p: [f64; 2]) -> [f64; 3] {
        if self.planar {
            [p[0].cos(), p[0].sin(), 0.0]
        } else {
            let (st, ct) = p[0].sin_cos();
            [st * p[1].cos(), st * p[1].sin(), ct]
        }
    }

    /// Evaluates a cell: `(ratio at the centre, upper bound over the cell)`.
    fn cell(&self, lo: [f64; 2], hi: [f64; 2]) -> (f64, Ranked<Cell>) {
        let d = self.dims();
        let mut c = [0.0; 2];
        let mut delta = 0.0;
        for i in 0..d {
            c[i] = 0.5 * (lo[i] + hi[i]);
            delta += 0.5 * (hi[i] - lo[i]);
        }
        let n = self.normal(c);
        let num = (self.support_t)(n) + self.ds;
        let den = (self.support_b)(n);
        let value = num / den;
        let low = den - self.r_b * delta;
        let ub = if low > 0.0 { (num + self.r_t * delta) / low } else { f64::INFINITY };
        (value, Ranked { ub: ub.max(value), cell: Cell { lo, hi } })
    }

    /// Best-first branch-and-bound: `(lower, bound, evaluations)`.
    fn maximise(&self) -> (f64, f64, usize) {
        use std::f64::consts::PI;
        let d = self.dims();
        let (lo0, hi0) = if self.planar { ([0.0, 0.0], [2.0 * PI, 0.0]) } else { ([0.0; 2], [PI, 2.0 * PI]) };
        let splits: usize = if self.planar { 64 } else { 16 };
        let mut heap = BinaryHeap::new();
        let (mut lower, mut evals) = (0.0f64, 0usize);
        for idx in 0..splits.pow(d as u32) {
            let (mut lo, mut hi) = (lo0, hi0);
            let mut r = idx;
            for i in 0..d {
                let j = r % splits;
                r /= splits;
                let step = (hi0[i] - lo0[i]) / splits as f64;
                lo[i] = lo0[i] + j as f64 * step;
                hi[i] = lo[i] + step;
            }
            let (v, cell) = self.cell(lo, hi);
            evals += 1;
            lower = lower.max(v);
            heap.push(cell);
        }
        loop {
            let Some(Ranked { ub, cell: top }) = heap.pop() else { return (lower, lower, evals) };
            if ub <= lower {
                return (lower, lower, evals);
            }
            if ub - lower <= ENCLOSING_TOLERANCE * lower || evals >= ENCLOSING_MAX_EVALUATIONS {
                return (lower, ub, evals);
            }
            // Split the widest angle (both angles carry the same Lipschitz weight).
            let i = if d == 2 && top.hi[1] - top.lo[1] > top.hi[0] - top.lo[0] { 1 } else { 0 };
            let mid = 0.5 * (top.lo[i] + top.hi[i]);
            let (mut hi1, mut lo2) = (top.hi, top.lo);
            hi1[i] = mid;
            lo2[i] = mid;
            for (lo, hi) in [(top.lo, hi1), (lo2, top.hi)] {
                let (v, cell) = self.cell(lo, hi);
                evals += 1;
                lower = lower.max(v);
                if cell.ub > lower {
                    heap.push(cell);
                }
            }
        }
    }
}

/// The primal branch-and-bound for a true shape: `max γ_base` over the offset's extreme points
/// `{e + ds·u}` (module documentation); `(lower, bound, evaluations)`.
fn extreme_points(base: &Superquadric, planar: bool, t: &TrueShape, ds: f64) -> (f64, f64, usize) {
    // Extreme-point pieces: (base point kind, Lipschitz weights, parameter boxes).
    let mut pieces: Vec<Piece> = vec![];
    let sphere_dims = if planar { 1 } else { 2 };
    let offset = |pieces: &mut Vec<Piece>, origin: Origin| {
        let (mut lo, mut hi, mut w) = origin.dims(planar);
        if ds > 0.0 {
            lo.push(0.0);
            hi.push(if planar { 2.0 * std::f64::consts::PI } else { std::f64::consts::PI });
            w.push(ds);
            if sphere_dims == 2 {
                lo.push(0.0);
                hi.push(2.0 * std::f64::consts::PI);
                w.push(ds);
            }
        }
        pieces.push(Piece { origin, lo, hi, w });
    };
    match t {
        TrueShape::Ball { radius } => offset(&mut pieces, Origin::Sphere { r: *radius }),
        TrueShape::Cuboid { half_extents: h } => {
            for s in 0..8 {
                let sg = |i: usize| if s >> i & 1 == 1 { -1.0 } else { 1.0 };
                offset(&mut pieces, Origin::Point([sg(0) * h[0], sg(1) * h[1], sg(2) * h[2]]));
            }
        }
        TrueShape::Cylinder { radius, half_height } => {
            offset(&mut pieces, Origin::Rim { r: *radius, z: *half_height });
            offset(&mut pieces, Origin::Rim { r: *radius, z: -*half_height });
        }
        TrueShape::Cone { radius, half_height } => {
            offset(&mut pieces, Origin::Rim { r: *radius, z: -*half_height });
            offset(&mut pieces, Origin::Point([0.0, 0.0, *half_height]));
        }
        TrueShape::ConvexPolyhedron { points } => {
            for p in points {
                offset(&mut pieces, Origin::Point(*p));
            }
        }
    }
    branch_and_bound(base, planar, &pieces)
}

/// Where the extreme points of the enclosed solid lie (before the offset).
#[derive(Debug, Clone, Copy)]
enum Origin {
    /// A vertex.
    Point([f64; 3]),
    /// A horizontal circle of radius `r` at height `z` around the local z axis (one angle).
    Rim { r: f64, z: f64 },
    /// A sphere of radius `r` about the origin (circle for planar forms).
    Sphere { r: f64 },
}

impl Origin {
    fn dims(&self, planar: bool) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        use std::f64::consts::PI;
        let ang = |w: f64| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
            if planar {
                (vec![0.0], vec![2.0 * PI], vec![w])
            } else {
                (vec![0.0, 0.0], vec![PI, 2.0 * PI], vec![w, w])
            }
        };
        match *self {
            Origin::Point(_) => (vec![], vec![], vec![]),
            Origin::Rim { r, .. } => (vec![0.0], vec![2.0 * PI], vec![r]),
            Origin::Sphere { r } => ang(r),
        }
    }
}

#[derive(Debug, Clone)]
struct Piece {
    origin: Origin,
    lo: Vec<f64>,
    hi: Vec<f64>,
    w: Vec<f64>,
}

/// Unit direction of the sphere angles (polar `θ`, azimuth `φ`), or of the circle angle when planar.
fn direction(planar: bool, p: &[f64]) -> [f64; 3] {
    if planar {
        [p[0].cos(), p[0].sin(), 0.0]
    } else {
        let (st, ct) = p[0].sin_cos();
        [st * p[1].cos(), st * p[1].sin(), ct]
    }
}

fn piece_point(planar: bool, piece: &Piece, p: &[f64]) -> [f64; 3] {
    let (e, rest) = match piece.origin {
        Origin::Point(v) => (v, p),
        Origin::Rim { r, z } => ([r * p[0].cos(), r * p[0].sin(), z], &p[1..]),
        Origin::Sphere { r } => {
            let u = direction(planar, p);
            let k = if planar { 1 } else { 2 };
            ([r * u[0], r * u[1], r * u[2]], &p[k..])
        }
    };
    if rest.is_empty() {
        return e;
    }
    let u = direction(planar, rest);
    let ds = piece.w[piece.w.len() - 1];
    [e[0] + ds * u[0], e[1] + ds * u[1], if planar { e[2] } else { e[2] + ds * u[2] }]
}

/// A parameter cell of the primal search: a piece and its parameter box.
struct PieceCell {
    piece: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// Best-first branch-and-bound of `max γ_base` over the pieces; returns `(lower, bound, evaluations)`.
fn branch_and_bound(base: &Superquadric, planar: bool, pieces: &[Piece]) -> (f64, f64, usize) {
    let rho = base.inradius_bound();
    let mut lower = 0.0f64;
    let mut evals = 0usize;
    let mut heap = std::collections::BinaryHeap::new();
    let eval_cell =
        |piece: usize, lo: Vec<f64>, hi: Vec<f64>, lower: &mut f64, evals: &mut usize| -> Ranked<PieceCell> {
            let pc = &pieces[piece];
            let c: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();
            let x = piece_point(planar, pc, &c);
            let g = base.gauge(&x);
            *evals += 1;
            *lower = lower.max(g);
            let radius: f64 = pc.w.iter().zip(lo.iter().zip(&hi)).map(|(w, (a, b))| w * (b - a) * 0.5).sum();
            Ranked { ub: g + radius / rho, cell: PieceCell { piece, lo, hi } }
        };
    for (i, pc) in pieces.iter().enumerate() {
        let dims = pc.lo.len();
        let splits = 8usize;
        let count = splits.pow(dims as u32);
        for idx in 0..count {
            let mut lo = pc.lo.clone();
            let mut hi = pc.hi.clone();
            let mut r = idx;
            for d in 0..dims {
                let j = r % splits;
                r /= splits;
                let step = (pc.hi[d] - pc.lo[d]) / splits as f64;
                lo[d] = pc.lo[d] + j as f64 * step;
                hi[d] = lo[d] + step;
            }
            let cell = eval_cell(i, lo, hi, &mut lower, &mut evals);
            heap.push(cell);
        }
    }
    loop {
        let Some(Ranked { ub, cell: top }) = heap.pop() else {
            return (lower, lower, evals);
        };
        if ub <= lower {
            return (lower, lower, evals);
        }
        if ub - lower <= ENCLOSING_TOLERANCE * lower
            || evals >= ENCLOSING_MAX_EVALUATIONS
            || top.lo.is_empty()
        {
            return (lower, ub.max(lower), evals);
        }
        let pc = &pieces[top.piece];
        let d = (0..top.lo.len())
            .max_by(|&a, &b| {
                (pc.w[a] * (top.hi[a] - top.lo[a])).total_cmp(&(pc.w[b] * (top.hi[b] - top.lo[b])))
            })
            .unwrap_or(0);
        let mid = 0.5 * (top.lo[d] + top.hi[d]);
        let (mut hi1, mut lo2) = (top.hi.clone(), top.lo.clone());
        hi1[d] = mid;
        lo2[d] = mid;
        let c1 = eval_cell(top.piece, top.lo, hi1, &mut lower, &mut evals);
        let c2 = eval_cell(top.piece, lo2, top.hi, &mut lower, &mut evals);
        for c in [c1, c2] {
            if c.ub > lower {
                heap.push(c);
            }
        }
    }
}
