//! Anti-collision constraints `hᵢ(q) ≤ 0` as objective terms `α Σᵢ p(hᵢ(q))` (paper sections 4, 6).
//!
//! Links are the segments `[M₁M₂]` between consecutive joint origins (the last one ends at the tip),
//! see [`crate::kinematics::forward`]; link `k` has capsule radius `r_b,k` \[m\]. Points are in the base frame,
//! obstacle surface functions `S` in the obstacle frame (`x_local = Rᵀ(x − t)` with the obstacle pose at
//! the sample time). Three constructions:
//!
//! * [`ConstraintKind::Points`] (eq. 46): `h = −S(X) + margin` at chosen points `X = M₁ + λ(M₂ − M₁)`
//!   given by link index and fraction `λ`;
//! * [`ConstraintKind::ClosestPoint`] (eqs. 39–45): for quadric obstacles (ellipse, ellipsoid, circle,
//!   sphere), the point of each link that minimises `S`, in closed form with `λ` clamped to `[0, 1]`;
//! * [`ConstraintKind::Euclidean`] (eqs. 48–55): for circles and spheres, `h = d_p² − d_m²` with `d_m` the
//!   exact distance from the centre to the link segment and `d_p = r_b + r₀ + d_s`.
//!
//! Margins ([`MarginMode`]):
//! * `paper` (eq. 37): `h = −S(X) + d_s²`. For circles and spheres elude uses the paper's own surface
//!   function `S = |X − c|² − r₀²` \[m²\] (eq. 56, i.e. r₀² times the normalised form), so the margin
//!   keeps `|X − c| ≥ √(r₀² + d_s²)` exactly as eq. 57; for the other (dimensionless) superquadrics
//!   `d_s²` \[m²\] only shifts the level set (about 1 mm for the paper's rectangle). It guarantees
//!   nothing in metres.
//! * `inflate`: the semi-axes grow by `d_s` and `h = −S_inflated(X)`. For a circle or sphere this is the
//!   exact offset surface (points outside keep a distance ≥ d_s); for other shapes it is close to, but
//!   not exactly, the offset surface, and a superquadric of exponent > 2 is inscribed in its box, so
//!   box corners stick out of it: accepted points can be closer than d_s to a true box (see the
//!   accuracy study).
//! * `guaranteed`: `h = −S'(X)` with `S' = S_inflated` scaled by a certified factor `k` so that the
//!   solid `S' ≤ 0` contains the whole `d_s`-offset of the obstacle's **true shape**
//!   ([`crate::avoidance::clearance::TrueShape`], or the superquadric itself when the obstacle has none); see
//!   [`Superquadric::enclosing_offset`] for the derivation and the bound. Guarantee: every constrained
//!   point with `h ≤ 0` is at exact Euclidean distance `≥ d_s` from the true shape (for planar forms, in
//!   the plane). For [`ConstraintKind::ClosestPoint`] this holds for the whole link segment; for
//!   [`ConstraintKind::Points`] only at the chosen points. `S'` keeps the form and exponents of `S`, so
//!   it stays smooth. Cost: the free space lost is the region between the offset shape and `S' = 0`;
//!   for the paper's rectangle (half-extents 0.46 × 0.2 m, power 8, `d_s = 0.2` m), `k = 1.0075`
//!   (certified to 1e-5), semi-axes 0.665 × 0.403 m; the rejected area is 1.046 m² against 1.020 m²
//!   for the exact offset rectangle (+2.6 %, 2.5 % of the sampled free space lost; Monte Carlo,
//!   `elude accuracy`); lower powers cost more (power 4: +9 %, power 2: +29 %). `elude accuracy` reports
//!   the cost per shape; shapes without a true shape (enclosing their own offset) get looser bounds in
//!   3-D (see the study's `certified_gap`).
//!   [`ConstraintKind::Euclidean`] is exact already and ignores the mode.
//!
//! Link radii are not part of `h` for the point constructions: include them in `d_s` (the paper's
//! convention); the Euclidean construction adds `r_b` explicitly.

use std::sync::Arc;

use crate::avoidance::arm::{Anchor, ArmCapsule};
use crate::avoidance::clearance::TrueShape;
use crate::avoidance::obstacle::Enclosed;
use crate::avoidance::obstacle::motion::{Motion, Pose};
use crate::avoidance::obstacle::superquadric::{Quadric, Superquadric};
use crate::avoidance::penalty::Penalty;
use crate::error::{Error, Result};
use crate::inverse::objective::{ConstraintCheck, SampleInfo, Term, TermContext};
use crate::kinematics::forward::link_point;
use crate::scalar::{Scalar, Vec3, c};

/// How the margin `d_s` enters the constraint: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MarginMode {
    /// `h = −S(X) + d_s²` (eq. 37).
    #[default]
    Paper,
    /// `h = −S_inflated(X)`, semi-axes grown by `d_s`.
    Inflate,
    /// `h = −S'(X)` with `S'` the inflated shape scaled to enclose the `d_s`-offset of the true shape
    /// (certified: `h ≤ 0` implies exact clearance `≥ d_s`).
    Guaranteed,
}

impl MarginMode {
    /// The surface function and constant shift a constraint uses for `shape` with margin `margin` \[m\]:
    /// `h ∝ shift − S_used(X)` (up to a positive factor: r₀² for circles and spheres in the paper
    /// margin, see [`ObstacleConstraint`]). `exact` is the obstacle's true shape (used by
    /// [`MarginMode::Guaranteed`] only; `None` encloses the offset of the superquadric itself).
    pub fn constraint_surface(
        self,
        shape: &Superquadric,
        margin: f64,
        exact: Option<&TrueShape>,
    ) -> Result<(Superquadric, f64)> {
        if !(margin >= 0.0 && margin.is_finite()) {
            return Err(Error::parameter("margin", margin, "a finite margin d_s >= 0 [m]"));
        }
        Ok(match self {
            // Circles and spheres use the paper's S = |X − c|² − r₀² (eq. 56), r₀² times the normalised
            // form: the boundary −r₀² S + d_s² = 0 is S = d_s² / r₀² (eq. 57).
            MarginMode::Paper => match *shape {
                Superquadric::Circle { r } | Superquadric::Sphere { r } => {
                    (*shape, margin * margin / (r * r))
                }
                _ => (*shape, margin * margin),
            },
            MarginMode::Inflate => (shape.inflated(margin)?, 0.0),
            MarginMode::Guaranteed => {
                let enclosed = exact.map_or(Enclosed::Itself, Enclosed::Exact);
                (shape.enclosing_offset(enclosed, margin)?.shape, 0.0)
            }
        })
    }
}

/// Which points of the arm are constrained.
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintKind {
    /// Chosen points `(link, λ)` on the joint-origin segments (eq. 46).
    Points(Vec<(usize, f64)>),
    /// The closest point of each listed capsule's segment to a quadric (eqs. 39–45); with the
    /// segment model capsule `k` is link `k`.
    ClosestPoint(Vec<usize>),
    /// Euclidean distance from a circle's or sphere's centre to each listed capsule's segment
    /// (eqs. 48–55); with the segment model capsule `k` is link `k`.
    Euclidean(Vec<usize>),
}

/// A set of anti-collision constraints between the arm and one obstacle, with one penalty function.
#[derive(Debug, Clone)]
pub struct ObstacleConstraint {
    name: String,
    kind: ConstraintKind,
    shape: Superquadric,
    shift: f64,
    /// Factor on `S`: r₀² for circles and spheres in the paper margin (eq. 56), 1 otherwise.
    s_scale: f64,
    /// The exact clearance \[m\] of the link capsules that the satisfied constraints claim to keep.
    promise: f64,
    penalty: Penalty,
    motion: Arc<dyn Motion>,
    pose: Pose,
    quadric: Option<Quadric>,
    base_quadric: Option<Quadric>,
    /// Euclidean: `d_p,k² = (r_b,k + r₀ + d_s)²` per listed link; `r₀`.
    dp2: Vec<f64>,
    /// The index of this constraint's obstacle among the poses measured at run time
    /// ([`SampleInfo::obstacles`]), if any.
    obstacle: Option<usize>,
    /// The number of joints (links of the segment model) the point indices were checked against.
    dof: usize,
    /// The arm's capsules ([`ArmCapsule`]) the closest-point and Euclidean constructions index.
    capsules: Arc<[ArmCapsule]>,
}

impl ObstacleConstraint {
    /// Builds the constraint set. `radii[k]` is link `k`'s capsule radius \[m\] (used by the Euclidean
    /// construction); `dof` bounds the link indices. `exact` is the obstacle's true shape, used by
    /// [`MarginMode::Guaranteed`] (`None`: the superquadric itself). Checks the shape, the margin, the
    /// penalty and that the construction suits the shape.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        kind: ConstraintKind,
        shape: Superquadric,
        margin: f64,
        mode: MarginMode,
        penalty: Penalty,
        motion: Arc<dyn Motion>,
        radii: &[f64],
        exact: Option<&TrueShape>,
    ) -> Result<Self> {
        let capsules: Arc<[ArmCapsule]> = (0..radii.len())
            .map(|k| ArmCapsule { anchor: Anchor::Segment(k), radius: radii[k], part: k + 1, body: k })
            .collect();
        Self::on_capsules(name, kind, shape, margin, mode, penalty, motion, capsules, radii.len(), exact)
    }

    /// As [`ObstacleConstraint::new`] on any capsules of the arm ([`crate::avoidance::arm`]): the
    /// closest-point and Euclidean constructions index `capsules` (checked), the points construction
    /// the `dof` joint-origin segments.
    #[allow(clippy::too_many_arguments)]
    pub fn on_capsules(
        name: impl Into<String>,
        kind: ConstraintKind,
        shape: Superquadric,
        margin: f64,
        mode: MarginMode,
        penalty: Penalty,
        motion: Arc<dyn Motion>,
        capsules: Arc<[ArmCapsule]>,
        dof: usize,
        exact: Option<&TrueShape>,
    ) -> Result<Self> {
        let name = name.into();
        let radii: Vec<f64> = capsules.iter().map(|c| c.radius).collect();
        shape.validate()?;
        penalty.validate()?;
        if !(margin >= 0.0 && margin.is_finite()) {
            return Err(Error::parameter(format!("{name}: margin"), margin, "a finite margin d_s >= 0 [m]"));
        }
        let check_link = |k: usize| -> Result<()> {
            if k >= dof {
                Err(Error::parameter(format!("{name}: link"), k, format!("a link index in 0..{dof}")))
            } else {
                Ok(())
            }
        };
        let ncap = capsules.len();
        let check_capsule = |k: usize| -> Result<()> {
            if k >= ncap {
                Err(Error::parameter(format!("{name}: capsule"), k, format!("a capsule index in 0..{ncap}")))
            } else {
                Ok(())
            }
        };
        let (shape_used, level) = if matches!(kind, ConstraintKind::Euclidean(_))
            && mode == MarginMode::Guaranteed
        {
            (shape, 0.0)
        } else {
            mode.constraint_surface(&shape, margin, exact).map_err(|e| {
                Error::parameter(format!("{name}: margin_mode {mode:?}"), e, "a margin the shape supports")
            })?
        };
        let s_scale = match (mode, shape) {
            (MarginMode::Paper, Superquadric::Circle { r } | Superquadric::Sphere { r }) => r * r,
            _ => 1.0,
        };
        let shift = level * s_scale;
        let mut dp2 = vec![];
        let mut quadric = None;
        match &kind {
            ConstraintKind::Points(points) => {
                if points.is_empty() {
                    return Err(Error::parameter(
                        format!("{name}: points"),
                        "[]",
                        "at least one (link, fraction)",
                    ));
                }
                for &(k, l) in points {
                    check_link(k)?;
                    if !(0.0..=1.0).contains(&l) {
                        return Err(Error::parameter(format!("{name}: fraction"), l, "a fraction in [0, 1]"));
                    }
                }
            }
            ConstraintKind::ClosestPoint(links) => {
                links.iter().try_for_each(|&k| check_capsule(k))?;
                quadric = Some(shape_used.quadric().ok_or_else(|| {
                    Error::parameter(
                        format!("{name}: shape"),
                        shape.kind(),
                        "a quadric (ellipse, circle, ellipsoid, sphere) for closest-point constraints; use points otherwise",
                    )
                })?);
            }
            ConstraintKind::Euclidean(links) => {
                links.iter().try_for_each(|&k| check_capsule(k))?;
                let r0 = match shape {
                    Superquadric::Circle { r } | Superquadric::Sphere { r } => r,
                    other => {
                        return Err(Error::parameter(
                            format!("{name}: shape"),
                            other.kind(),
                            "a circle or sphere for Euclidean constraints",
                        ));
                    }
                };
                dp2 = links.iter().map(|&k| (radii[k] + r0 + margin).powi(2)).collect();
            }
        }
        // The skeleton constructions keep the link axis d_s away (the paper folds r_b into d_s): the
        // capsules then keep d_s − r_b; the Euclidean construction adds r_b explicitly.
        let links: Vec<usize> = match &kind {
            ConstraintKind::Points(p) => p.iter().map(|&(k, _)| k).collect(),
            ConstraintKind::ClosestPoint(l) | ConstraintKind::Euclidean(l) => l.clone(),
        };
        let r_max = match &kind {
            // Points lie on the joint-origin segments: the radius of the segment model's link.
            ConstraintKind::Points(_) if ncap == dof => links.iter().map(|&k| radii[k]).fold(0.0, f64::max),
            ConstraintKind::Points(_) => 0.0,
            _ => links.iter().map(|&k| radii[k]).fold(0.0, f64::max),
        };
        // In the paper margin a circle or sphere keeps |X − c| ≥ √(r₀² + d_s²) (eq. 57): that is its
        // metric promise; elsewhere the promise is the margin the user asked for.
        let skeleton = match (mode, shape) {
            (MarginMode::Paper, Superquadric::Circle { r } | Superquadric::Sphere { r }) => {
                (r * r + margin * margin).sqrt() - r
            }
            _ => margin,
        };
        let promise = match kind {
            ConstraintKind::Euclidean(_) => margin,
            _ => skeleton - r_max,
        };
        let pose = motion.pose(0.0);
        let mut s = ObstacleConstraint {
            name,
            kind,
            shape: shape_used,
            shift,
            s_scale,
            promise,
            penalty,
            motion,
            pose,
            quadric,
            base_quadric: None,
            dp2,
            obstacle: None,
            dof,
            capsules,
        };
        s.set_time(0.0);
        Ok(s)
    }

    /// The number of scalar constraints `hᵢ`.
    pub fn len(&self) -> usize {
        match &self.kind {
            ConstraintKind::Points(p) => p.len(),
            ConstraintKind::ClosestPoint(l) | ConstraintKind::Euclidean(l) => l.len(),
        }
    }

    /// Whether there is no constraint.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The obstacle pose at the current sample.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The exact capsule clearance \[m\] this constraint set claims to keep when all its constraints
    /// hold: `d_s` for the Euclidean construction, `d_s − r_b` (largest radius of its links) for the
    /// skeleton constructions — with `√(r₀² + d_s²) − r₀` in place of `d_s` for circles and spheres in
    /// the paper margin (eq. 57) — whatever the margin mode (the accuracy study measures how far each
    /// mode delivers it).
    pub fn promised_clearance(&self) -> f64 {
        self.promise
    }

    /// The boundary `h = 0` of the constraint at a point, as a level set of a surface function in the
    /// obstacle frame: `(S, level)` with the boundary `S(x) = level` (the inflated shape and 0, or the
    /// shape and `d_s² / s` for the paper margin).
    pub fn boundary(&self) -> (Superquadric, f64) {
        (self.shape, self.shift / self.s_scale)
    }

    /// Moves the obstacle to its pose at time `t` \[s\].
    pub fn set_time(&mut self, t: f64) {
        self.set_pose(self.motion.pose(t));
    }

    /// Places the obstacle at `pose`.
    pub fn set_pose(&mut self, pose: Pose) {
        self.pose = pose;
        self.base_quadric = self.quadric.map(|q| q.transformed(&self.pose.rotation, &self.pose.translation));
    }

    /// Takes this constraint's obstacle pose from entry `index` of the poses measured at run time
    /// ([`SampleInfo::obstacles`], set through [`crate::control::Controller::set_obstacle_pose`])
    /// whenever they are given; without them it follows its motion.
    pub fn for_obstacle(mut self, index: usize) -> Self {
        self.obstacle = Some(index);
        self
    }

    /// The obstacle index given by [`ObstacleConstraint::for_obstacle`].
    pub fn obstacle(&self) -> Option<usize> {
        self.obstacle
    }

    /// Moves the obstacle for a sample: to its measured pose when the sample carries one for it,
    /// else to its motion's pose at the sample time.
    pub fn begin(&mut self, sample: &SampleInfo<'_>) {
        match self.obstacle.and_then(|i| sample.obstacles.get(i)) {
            Some(p) => self.set_pose(*p),
            None => self.set_time(sample.t),
        }
    }

    /// Whether every constraint holds (`h ≤ 0`) at `frames`.
    pub fn satisfied(&self, ctx: &TermContext<'_, f64>) -> bool {
        let mut ok = true;
        self.for_each_h(ctx, |_, h| ok &= h <= 0.0);
        ok
    }

    /// The penalty.
    pub fn penalty(&self) -> Penalty {
        self.penalty
    }

    /// Calls `f(i, hᵢ)` for every constraint at the frames of `ctx`.
    #[inline]
    pub fn for_each_h<T: Scalar>(&self, ctx: &TermContext<'_, T>, mut f: impl FnMut(usize, T)) {
        match &self.kind {
            ConstraintKind::Points(points) => {
                for (i, &(k, l)) in points.iter().enumerate() {
                    let x = link_point(ctx.frames, k, l);
                    let s = self.shape.surface(&self.pose.to_local(&x));
                    f(i, c::<T>(self.shift) - s * self.s_scale);
                }
            }
            ConstraintKind::ClosestPoint(links) => {
                if let Some(q) = &self.base_quadric {
                    for (i, &k) in links.iter().enumerate() {
                        let (a, b) = self.capsules[k].ends(ctx.frames);
                        let (_, v) = q.closest_on_segment(&a, &b);
                        f(i, c::<T>(self.shift) - v * self.s_scale);
                    }
                }
            }
            ConstraintKind::Euclidean(links) => {
                let n0 = self.pose.translation;
                for (i, &k) in links.iter().enumerate() {
                    let (a, b) = self.capsules[k].ends(ctx.frames);
                    let d2 = segment_distance2(&a, &b, &n0);
                    f(i, c::<T>(self.dp2[i]) - d2);
                }
            }
        }
    }
}

/// Squared distance from `n0` to the segment `[a, b]` (eqs. 51–54): `λ_m = (AN₀·AB)/(AB·AB)` clamped to
/// `[0, 1]`, `d² = |AN₀ − λ_m AB|²`. A zero-length segment gives `|AN₀|²`.
#[inline]
pub fn segment_distance2<T: Scalar>(a: &Vec3<T>, b: &Vec3<T>, n0: &Vec3<f64>) -> T {
    let an = [c::<T>(n0[0]) - a[0], c::<T>(n0[1]) - a[1], c::<T>(n0[2]) - a[2]];
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let abab = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let anab = an[0] * ab[0] + an[1] * ab[1] + an[2] * ab[2];
    let lambda = if abab.re() <= 0.0 {
        T::zero()
    } else {
        let l = anab / abab;
        if l.re() <= 0.0 {
            T::zero()
        } else if l.re() >= 1.0 {
            T::one()
        } else {
            l
        }
    };
    let d = [an[0] - lambda * ab[0], an[1] - lambda * ab[1], an[2] - lambda * ab[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

impl Term for ObstacleConstraint {
    fn name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> Option<usize> {
        Some(self.dof)
    }

    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let mut s = T::zero();
        let p = self.penalty;
        self.for_each_h(ctx, |_, h| s += p.apply(h));
        s
    }

    fn begin_sample(&mut self, sample: &SampleInfo<'_>) {
        self.begin(sample);
    }

    fn check(&self, ctx: &TermContext<'_, f64>) -> ConstraintCheck {
        let mut out = ConstraintCheck { h_max: None, violated: 0 };
        let p = self.penalty;
        self.for_each_h(ctx, |_, h| out.add(h, p.violated(h)));
        out
    }

    fn has_derivatives(&self) -> bool {
        true
    }

    fn derivatives(
        &self,
        ctx: &TermContext<'_, f64>,
        kin: &crate::kinematics::chainrule::FrameDerivatives,
        weight: f64,
        acc: &mut crate::kinematics::chainrule::Accumulator<'_>,
    ) {
        self.chain_rule(ctx, kin, weight, acc);
    }
}

// ---- Fast derivatives (chain rule through the link points) -------------------------------------------
//
// Each constraint `hᵢ` depends on one link point (points) or on the two end points of a link
// (closest point, Euclidean). The penalty is composed by hand, `∇p = p'∇h`,
// `∇²p = p''∇h∇hᵀ + p'∇²h`, with `p, p', p''` from a second-order dual at `h`; a constraint whose
// penalty is flat there (`p' = p'' = 0`, e.g. outside the limited penalty's range) costs one `f64`
// evaluation. `∇_X h`, `∇²_X h` over the 3 point coordinates of a chosen point come from vector
// duals; over the 6 end-point coordinates of a link (closest point, Euclidean) in closed form by
// the envelope theorem ([`segment_envelope`]); then [`crate::kinematics::chainrule::Accumulator::add_points`]
// carries them to `q`. `tests/fast_vs_ad.rs` and `tests/constraint_derivatives.rs` check both
// against automatic differentiation and finite differences.

use crate::kinematics::chainrule::{Accumulator, FrameDerivatives, PointRef};
use crate::scalar::Mat3;
use nalgebra::{Const, U1};
use num_dual::{Dual2_64, Dual2SVec64, DualSVec64};

/// `(∇h, ∇²h)` (row-major) of `h` at the point coordinates `x`, in one vector-dual evaluation: of
/// `h2` on second-order vector duals (value, gradient and Hessian together) when `hessian`, else of
/// `h1` on first-order vector duals.
#[inline]
fn point_derivatives<const N: usize>(
    x: &[f64; N],
    hessian: bool,
    h2: impl Fn(&[Dual2SVec64<N>; N]) -> Dual2SVec64<N>,
    h1: impl Fn(&[DualSVec64<N>; N]) -> DualSVec64<N>,
    g: &mut [f64],
    hh: &mut [f64],
) {
    if hessian {
        let xd: [Dual2SVec64<N>; N] = std::array::from_fn(|c| Dual2SVec64::from_re(x[c]).derivative(c));
        let v = h2(&xd);
        let (grad, hess) = (v.v1.unwrap_generic(U1, Const::<N>), v.v2.unwrap_generic(Const::<N>, Const::<N>));
        for a in 0..N {
            g[a] = grad[a];
            for b in 0..N {
                hh[a * N + b] = hess[(a, b)];
            }
        }
    } else {
        let xd: [DualSVec64<N>; N] = std::array::from_fn(|c| DualSVec64::from_re(x[c]).derivative(c));
        let grad = h1(&xd).eps.unwrap_generic(Const::<N>, U1);
        g[..N].copy_from_slice(grad.as_slice());
    }
}

/// Gradient and Hessian over `x = (a, b)` (6 coordinates, row-major Hessian) of
/// `f(a, b) = φ(P)`, `P = (1 − λ) a + λ b`, for a quadratic `φ` (gradient `gφ` at `P`, constant
/// symmetric Hessian `Hφ`), with `λ` the minimiser of `φ` on the segment as chosen by the value code.
/// Envelope theorem: `∇f = [(1 − λ) gφ; λ gφ]`; with `λ` fixed (clamped at an end, or a degenerate
/// segment) `∇²f = Jᵀ Hφ J`, `J = [(1 − λ) I, λ I]`; at an interior minimiser (`gφ·w = 0`,
/// `w = b − a`) `λ` moves with `x`, and `∇²f = Jᵀ Hφ J − v vᵀ / (wᵀ Hφ w)` with
/// `v = ∂∇f/∂λ = [−gφ + (1 − λ) Hφ w; gφ + λ Hφ w]`.
#[allow(clippy::too_many_arguments)]
fn segment_envelope(
    lambda: f64,
    interior: bool,
    gphi: &[f64; 3],
    hphi: &Mat3<f64>,
    w: &[f64; 3],
    hessian: bool,
    g: &mut [f64; 6],
    hh: &mut [f64; 36],
) {
    let (la, lb) = (1.0 - lambda, lambda);
    for i in 0..3 {
        g[i] = la * gphi[i];
        g[3 + i] = lb * gphi[i];
    }
    if !hessian {
        return;
    }
    let wts = [[la * la, la * lb], [lb * la, lb * lb]];
    for (bi, wrow) in wts.iter().enumerate() {
        for (bj, &wt) in wrow.iter().enumerate() {
            for i in 0..3 {
                for j in 0..3 {
                    hh[(3 * bi + i) * 6 + 3 * bj + j] = wt * hphi[i][j];
                }
            }
        }
    }
    if interior {
        let hw: [f64; 3] = std::array::from_fn(|i| hphi[i][0] * w[0] + hphi[i][1] * w[1] + hphi[i][2] * w[2]);
        let whw = w[0] * hw[0] + w[1] * hw[1] + w[2] * hw[2];
        if whw > 0.0 {
            let v: [f64; 6] = std::array::from_fn(|k| {
                let i = k % 3;
                if k < 3 { -gphi[i] + la * hw[i] } else { gphi[i] + lb * hw[i] }
            });
            for a in 0..6 {
                for b in 0..6 {
                    hh[a * 6 + b] -= v[a] * v[b] / whw;
                }
            }
        }
    }
}

/// `λ` of [`segment_distance2`] (the clamped foot of `n0` on `[a, b]`) and whether it is interior.
fn segment_lambda(a: &Vec3<f64>, b: &Vec3<f64>, n0: &Vec3<f64>) -> (f64, bool) {
    let an = [n0[0] - a[0], n0[1] - a[1], n0[2] - a[2]];
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let abab = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    if abab <= 0.0 {
        return (0.0, false);
    }
    let l = (an[0] * ab[0] + an[1] * ab[1] + an[2] * ab[2]) / abab;
    if l <= 0.0 {
        (0.0, false)
    } else if l >= 1.0 {
        (1.0, false)
    } else {
        (l, true)
    }
}

/// Composes the penalty `p(h)` (value and derivatives at `h` in `p`) in place with `∇h`, `∇²h`
/// over `dim` point coordinates: `∇p = p'∇h`, `∇²p = p''∇h∇hᵀ + p'∇²h` (the Hessian only when
/// `hessian`).
fn compose_penalty(p: &Dual2_64, dim: usize, hessian: bool, g: &mut [f64], hh: &mut [f64]) {
    if hessian {
        for a in 0..dim {
            for b in 0..dim {
                hh[a * dim + b] = p.v2 * g[a] * g[b] + p.v1 * hh[a * dim + b];
            }
        }
    }
    for v in g[..dim].iter_mut() {
        *v *= p.v1;
    }
}

/// [`compose_penalty`] over anchored points, added through [`Accumulator::add_anchored`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn compose_anchored(
    acc: &mut Accumulator<'_>,
    kin: &FrameDerivatives,
    points: &[PointRef],
    p: &Dual2_64,
    g: &mut [f64],
    hh: &mut [f64],
    hessian: bool,
    weight: f64,
) {
    let dim = 3 * points.len();
    compose_penalty(p, dim, hessian, g, hh);
    acc.add_anchored(kin, points, &g[..dim], &hh[..dim * dim], weight);
}

/// Negates the first `dim` gradient entries and the `dim × dim` Hessian, scaled by `s`
/// (`h = shift − s·f` ⇒ `∇h = −s∇f`, `∇²h = −s∇²f`).
fn negate_scaled(s: f64, hessian: bool, g: &mut [f64; 6], hh: &mut [f64; 36]) {
    for v in g.iter_mut() {
        *v *= -s;
    }
    if hessian {
        for v in hh.iter_mut() {
            *v *= -s;
        }
    }
}

impl ObstacleConstraint {
    /// The fast path of [`Term::derivatives`].
    fn chain_rule(
        &self,
        ctx: &TermContext<'_, f64>,
        kin: &FrameDerivatives,
        weight: f64,
        acc: &mut Accumulator<'_>,
    ) {
        let pen = self.penalty;
        let frames = ctx.frames;
        let hessian = acc.wants_hessian();
        let mut g = [0.0; 6];
        let mut hh = [0.0; 36];
        // Composes the penalty and adds it; `dim` point coordinates, `g`/`hh` hold ∇h, ∇²h.
        let compose = |acc: &mut Accumulator<'_>,
                       points: &[(usize, f64)],
                       p: &Dual2_64,
                       g: &mut [f64; 6],
                       hh: &mut [f64; 36]| {
            let dim = 3 * points.len();
            compose_penalty(p, dim, hessian, g, hh);
            acc.add_points(kin, points, &g[..dim], &hh[..dim * dim], weight);
        };
        // A capsule's two ends: gathered per frame origin for the segment model, else anchored.
        let add_capsule = |acc: &mut Accumulator<'_>,
                           cap: &ArmCapsule,
                           ends: (&Vec3<f64>, &Vec3<f64>),
                           p: &Dual2_64,
                           g: &mut [f64; 6],
                           hh: &mut [f64; 36]| match cap.anchor {
            Anchor::Segment(k) => compose(acc, &[(k, 0.0), (k + 1, 0.0)], p, g, hh),
            _ => compose_anchored(acc, kin, &cap.point_refs(ends.0, ends.1), p, g, hh, hessian, weight),
        };
        let penalty_at = |h: f64| -> Option<Dual2_64> {
            let p = pen.apply(Dual2_64::new(h, 1.0, 0.0));
            if p.v1 == 0.0 && p.v2 == 0.0 { None } else { Some(p) }
        };
        match &self.kind {
            ConstraintKind::Points(points) => {
                for &(k, l) in points {
                    let x = link_point(frames, k, l);
                    let h = self.shift - self.shape.surface(&self.pose.to_local(&x)) * self.s_scale;
                    acc.value += weight * pen.apply(h);
                    let Some(p) = penalty_at(h) else { continue };
                    point_derivatives::<3>(
                        &x,
                        hessian,
                        |x| {
                            c::<Dual2SVec64<3>>(self.shift)
                                - self.shape.surface(&self.pose.to_local(x)) * self.s_scale
                        },
                        |x| {
                            c::<DualSVec64<3>>(self.shift)
                                - self.shape.surface(&self.pose.to_local(x)) * self.s_scale
                        },
                        &mut g,
                        &mut hh,
                    );
                    compose(acc, &[(k, l)], &p, &mut g, &mut hh);
                }
            }
            ConstraintKind::ClosestPoint(links) => {
                let Some(q) = &self.base_quadric else { return };
                let hq: Mat3<f64> = std::array::from_fn(|i| std::array::from_fn(|j| q.q[i][j] + q.q[j][i]));
                for &k in links {
                    let cap = &self.capsules[k];
                    let (a, b) = cap.ends(frames);
                    let (lambda, s) = q.closest_on_segment(&a, &b);
                    let h = self.shift - s * self.s_scale;
                    let p = pen.apply(Dual2_64::new(h, 1.0, 0.0));
                    acc.value += weight * p.re;
                    if p.v1 == 0.0 && p.v2 == 0.0 {
                        continue;
                    }
                    let w = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                    let pt: [f64; 3] = std::array::from_fn(|i| a[i] + lambda * w[i]);
                    let gq: [f64; 3] = std::array::from_fn(|i| {
                        hq[i][0] * pt[0] + hq[i][1] * pt[1] + hq[i][2] * pt[2] + q.b[i]
                    });
                    let interior = lambda > 0.0 && lambda < 1.0;
                    segment_envelope(lambda, interior, &gq, &hq, &w, hessian, &mut g, &mut hh);
                    negate_scaled(self.s_scale, hessian, &mut g, &mut hh);
                    add_capsule(acc, cap, (&a, &b), &p, &mut g, &mut hh);
                }
            }
            ConstraintKind::Euclidean(links) => {
                let n0 = self.pose.translation;
                // φ(P) = |P − n₀|²: gφ = 2(P − n₀), Hφ = 2I.
                const TWO_I: Mat3<f64> = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
                for (i, &k) in links.iter().enumerate() {
                    let cap = &self.capsules[k];
                    let (a, b) = cap.ends(frames);
                    let (lambda, interior) = segment_lambda(&a, &b, &n0);
                    let w = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                    let dv: [f64; 3] = std::array::from_fn(|j| a[j] + lambda * w[j] - n0[j]);
                    let h = self.dp2[i] - (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
                    let p = pen.apply(Dual2_64::new(h, 1.0, 0.0));
                    acc.value += weight * p.re;
                    if p.v1 == 0.0 && p.v2 == 0.0 {
                        continue;
                    }
                    let gphi = dv.map(|v| 2.0 * v);
                    segment_envelope(lambda, interior, &gphi, &TWO_I, &w, hessian, &mut g, &mut hh);
                    negate_scaled(1.0, hessian, &mut g, &mut hh);
                    add_capsule(acc, cap, (&a, &b), &p, &mut g, &mut hh);
                }
            }
        }
    }
}
