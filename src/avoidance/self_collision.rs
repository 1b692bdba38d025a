//! Self-collision avoidance: constraints between pairs of the arm's capsules, and the exact
//! self-clearance monitor on the true bodies.
//!
//! # Pairs
//!
//! Every pair of capsules ([`crate::avoidance::arm`]) on two different parts that are not adjacent
//! (parts `p` and `p + 1` share a joint; part 0 is the base) is checked, except pairs whose links are
//! disabled: by an SRDF (`disable_collisions`, [`crate::model::srdf`]) or by the user's list of link
//! pairs. With the segment model a part's capsule stands for all the links of the part.
//!
//! # Constraint
//!
//! For capsules `i`, `j` with segments `sᵢ`, `sⱼ`, radii `rᵢ`, `rⱼ` and margin `d_s` \[m\], as the
//! Euclidean obstacle construction (eq. 48):
//!
//! `h = (rᵢ + rⱼ + d_s)² − d²(sᵢ, sⱼ)` \[m²\],
//!
//! `d` the distance between the segments ([`crate::avoidance::pair_distance`]), so `h ≤ 0` exactly when
//! the capsules are at least `d_s` apart. Each `h` goes through the penalty function; derivatives
//! over the 12 end coordinates are in closed form ([`segment_distance2_derivatives`]), carried to `q` by the chain rule through anchored points.

use std::sync::Arc;

use num_dual::Dual2_64;
use serde::Deserialize;

use crate::avoidance::arm::{ArmCapsule, ArmGeometry, Placed};
use crate::avoidance::clearance::bodies::placed_signed_distance;
use crate::avoidance::constraint::compose_anchored;
use crate::avoidance::monitor::{Monitor, Observation};
use crate::avoidance::pair_distance::{DEGENERATE_LEN2, segment_segment_closest, segment_segment_distance2};
use crate::avoidance::penalty::Penalty;
use crate::error::{Error, Result};
use crate::inverse::objective::{ConstraintCheck, Term, TermContext};
use crate::kinematics::chainrule::{Accumulator, FrameDerivatives};
use crate::kinematics::forward::Frame;
use crate::kinematics::pose::Pose;
use crate::model::srdf::Srdf;
use crate::scalar::{Scalar, c};

/// The `[self_collision]` table of a scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelfCollisionSpec {
    /// Whether the constraints act (default `true`); `false` only measures the self-clearance.
    #[serde(default = "default_true")]
    pub avoid: bool,
    /// Penalty weight α (default 1).
    #[serde(default = "default_weight")]
    pub weight: f64,
    /// The penalty function (default `limited_internal` with `h0 = −0.01` m²).
    #[serde(default = "default_penalty")]
    pub penalty: Penalty,
    /// Security margin d_s \[m\] between the capsules (default 0.01).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Link pairs never checked, besides adjacent links and the SRDF's.
    #[serde(default)]
    pub disabled: Vec<[String; 2]>,
}

fn default_true() -> bool {
    true
}
fn default_weight() -> f64 {
    1.0
}
fn default_penalty() -> Penalty {
    Penalty::LimitedInternal { h0: -0.01 }
}
fn default_margin() -> f64 {
    0.01
}

impl Default for SelfCollisionSpec {
    fn default() -> Self {
        SelfCollisionSpec {
            avoid: true,
            weight: default_weight(),
            penalty: default_penalty(),
            margin: default_margin(),
            disabled: vec![],
        }
    }
}

/// What a [`SelfCollisionSpec`] builds for a controller on one arm geometry
/// ([`SelfCollisionSpec::build`]).
#[derive(Debug, Clone)]
pub struct SelfCollisionParts {
    /// The exact self-clearance monitor over the checked body pairs (built also when `avoid` is off:
    /// the self-clearance is then only measured).
    pub monitor: SelfClearanceMonitor,
    /// The weighted constraint term `(α, term)`, when the spec avoids.
    pub term: Option<(f64, SelfCollision)>,
}

impl SelfCollisionSpec {
    /// The monitor and (with `avoid`) the weighted constraints between the pairs of `geometry` that
    /// neither adjacency, `srdf`'s `disable_collisions` nor the spec's `disabled` list exclude.
    ///
    /// Errors: a non-finite weight, a margin or penalty out of range ([`SelfCollision::new`]; checked
    /// only with `avoid`). The SRDF's link names are not checked here ([`Srdf::check_links`]).
    pub fn build(&self, geometry: Arc<ArmGeometry>, srdf: Option<&Srdf>) -> Result<SelfCollisionParts> {
        if !self.weight.is_finite() {
            return Err(Error::parameter("self_collision.weight", self.weight, "expected a finite weight"));
        }
        let filter = PairFilter::new(srdf, &self.disabled);
        let term = if self.avoid {
            Some((self.weight, SelfCollision::new(&geometry, &filter, self.margin, self.penalty)?))
        } else {
            None
        };
        Ok(SelfCollisionParts { monitor: SelfClearanceMonitor::new(geometry, &filter), term })
    }
}

/// Which pairs are checked: the exclusions of the [module documentation](self).
#[derive(Debug, Clone, Default)]
pub struct PairFilter {
    /// Disabled link pairs (SRDF and user), order-insensitive.
    pub disabled: Vec<(String, String)>,
}

impl PairFilter {
    /// The exclusions of an SRDF plus the user's pairs.
    pub fn new(srdf: Option<&Srdf>, user: &[[String; 2]]) -> Self {
        let mut disabled: Vec<(String, String)> = srdf
            .map(|s| s.pairs.iter().map(|(a, b, _)| (a.clone(), b.clone())).collect())
            .unwrap_or_default();
        disabled.extend(user.iter().map(|[a, b]| (a.clone(), b.clone())));
        PairFilter { disabled }
    }

    /// Whether links `a`, `b` are disabled (each may be several names joined by `+`: any pair of
    /// them disables).
    pub fn disabled(&self, a: &str, b: &str) -> bool {
        a.split('+').any(|x| {
            b.split('+')
                .any(|y| self.disabled.iter().any(|(l1, l2)| (l1 == x && l2 == y) || (l1 == y && l2 == x)))
        })
    }

    /// Whether bodies `x`, `y` of `geometry` are checked.
    pub fn checks(&self, geometry: &ArmGeometry, x: usize, y: usize) -> bool {
        let (bx, by) = (&geometry.bodies()[x], &geometry.bodies()[y]);
        bx.part.abs_diff(by.part) >= 2 && !self.disabled(&bx.link, &by.link)
    }

    /// The checked capsule pairs `(i, j)`, `i < j`, at least one moved by a joint.
    pub fn capsule_pairs(&self, geometry: &ArmGeometry) -> Vec<(usize, usize)> {
        let caps = geometry.capsules();
        let mut out = vec![];
        for i in 0..caps.len() {
            for j in i + 1..caps.len() {
                if (caps[i].is_fixed() && caps[j].is_fixed())
                    || !self.checks(geometry, caps[i].body, caps[j].body)
                {
                    continue;
                }
                out.push((i, j));
            }
        }
        out
    }

    /// The checked body pairs `(x, y)`, `x < y`.
    pub fn body_pairs(&self, geometry: &ArmGeometry) -> Vec<(usize, usize)> {
        let n = geometry.bodies().len();
        (0..n)
            .flat_map(|x| (x + 1..n).map(move |y| (x, y)))
            .filter(|&(x, y)| self.checks(geometry, x, y))
            .collect()
    }
}

/// The self-collision constraints as one objective term.
#[derive(Debug, Clone)]
pub struct SelfCollision {
    capsules: Arc<[ArmCapsule]>,
    /// `(i, j, (rᵢ + rⱼ + d_s)²)`.
    pairs: Vec<(usize, usize, f64)>,
    penalty: Penalty,
    dof: usize,
}

impl SelfCollision {
    /// The constraints between the checked capsule pairs of `geometry` with margin `margin` \[m\].
    pub fn new(geometry: &ArmGeometry, filter: &PairFilter, margin: f64, penalty: Penalty) -> Result<Self> {
        penalty.validate().map_err(|e| e.within("self_collision"))?;
        if !(margin >= 0.0 && margin.is_finite()) {
            return Err(Error::parameter("self_collision.margin", margin, "a finite margin d_s >= 0 [m]"));
        }
        let caps = geometry.capsules();
        let pairs = filter
            .capsule_pairs(geometry)
            .into_iter()
            .map(|(i, j)| (i, j, (caps[i].radius + caps[j].radius + margin).powi(2)))
            .collect();
        Ok(SelfCollision { capsules: caps.into(), pairs, penalty, dof: geometry.dof() })
    }

    /// The number of scalar constraints (capsule pairs).
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether there is no pair.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The capsule pairs `(i, j)`.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.pairs.iter().map(|&(i, j, _)| (i, j))
    }

    #[inline]
    fn h<T: Scalar>(&self, frames: &[Frame<T>], i: usize, j: usize, dp2: f64) -> T {
        let (a1, b1) = self.capsules[i].ends(frames);
        let (a2, b2) = self.capsules[j].ends(frames);
        c::<T>(dp2) - segment_segment_distance2(&a1, &b1, &a2, &b2)
    }
}

impl Term for SelfCollision {
    fn name(&self) -> &str {
        "self_collision"
    }

    fn dof(&self) -> Option<usize> {
        Some(self.dof)
    }

    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let mut s = T::zero();
        for &(i, j, dp2) in &self.pairs {
            s += self.penalty.apply(self.h(ctx.frames, i, j, dp2));
        }
        s
    }

    fn check(&self, ctx: &TermContext<'_, f64>) -> ConstraintCheck {
        let mut out = ConstraintCheck { h_max: None, violated: 0 };
        for &(i, j, dp2) in &self.pairs {
            let h = self.h(ctx.frames, i, j, dp2);
            out.add(h, self.penalty.violated(h));
        }
        out
    }

    fn has_derivatives(&self) -> bool {
        true
    }

    fn derivatives(
        &self,
        ctx: &TermContext<'_, f64>,
        kin: &FrameDerivatives,
        weight: f64,
        acc: &mut Accumulator<'_>,
    ) {
        let hessian = acc.wants_hessian();
        let mut g = [0.0; 12];
        let mut hh = [0.0; 144];
        for &(i, j, dp2) in &self.pairs {
            let h = self.h(ctx.frames, i, j, dp2);
            let p = self.penalty.apply(Dual2_64::new(h, 1.0, 0.0));
            acc.value += weight * p.re;
            if p.v1 == 0.0 && p.v2 == 0.0 {
                continue;
            }
            let (a1, b1) = self.capsules[i].ends(ctx.frames);
            let (a2, b2) = self.capsules[j].ends(ctx.frames);
            // ∇h = −∇f, ∇²h = −∇²f for f = d² (closed form, `segment_distance2_derivatives`).
            segment_distance2_derivatives(&a1, &b1, &a2, &b2, hessian, &mut g, &mut hh);
            for v in g.iter_mut() {
                *v = -*v;
            }
            if hessian {
                for v in hh.iter_mut() {
                    *v = -*v;
                }
            }
            let [ra, rb] = self.capsules[i].point_refs(&a1, &b1);
            let [rc, rd] = self.capsules[j].point_refs(&a2, &b2);
            compose_anchored(acc, kin, &[ra, rb, rc, rd], &p, &mut g, &mut hh, hessian, weight);
        }
    }
}

/// Gradient and (with `hessian`) Hessian, row-major 12 × 12, of the squared distance
/// `f = d²(s₁, s₂)` between segments `a₁b₁`, `a₂b₂` over `x = (a₁, b₁, a₂, b₂)`, in closed form.
///
/// With the closest parameters `(s, t)` of [`segment_segment_closest`] (`P = a₁ + s d₁`,
/// `Q = a₂ + t d₂`, `r = P − Q`), `f = |r|²` and by the envelope theorem `∇f = 2 Jᵀ r` with
/// `J = [(1 − s) I, s I, −(1 − t) I, −t I]`. At fixed parameters `∇²f = 2 JᵀJ`; the parameters that
/// are strictly inside `(0, 1)` (the free ones, `u`) move with `x`, and
/// `∇²f = 2 JᵀJ − V M⁻¹ Vᵀ` with `M = ∂²f/∂u²` (`∂²f/∂s² = 2 d₁·d₁`, `∂²f/∂s∂t = −2 d₁·d₂`,
/// `∂²f/∂t² = 2 d₂·d₂`) and `V = ∂(∇ₓf)/∂u`:
/// `∂/∂s = 2 ([−r; r; 0; 0] + Jᵀ d₁)`, `∂/∂t = 2 ([0; 0; r; −r] − Jᵀ d₂)`.
pub fn segment_distance2_derivatives(
    a1: &[f64; 3],
    b1: &[f64; 3],
    a2: &[f64; 3],
    b2: &[f64; 3],
    hessian: bool,
    g: &mut [f64; 12],
    hh: &mut [f64; 144],
) {
    let cl = segment_segment_closest(a1, b1, a2, b2);
    let (s, t) = (cl.s, cl.t);
    let d1: [f64; 3] = std::array::from_fn(|i| b1[i] - a1[i]);
    let d2: [f64; 3] = std::array::from_fn(|i| b2[i] - a2[i]);
    let r: [f64; 3] = std::array::from_fn(|i| a1[i] + s * d1[i] - a2[i] - t * d2[i]);
    let cw = [1.0 - s, s, -(1.0 - t), -t];
    for b in 0..4 {
        for i in 0..3 {
            g[3 * b + i] = 2.0 * cw[b] * r[i];
        }
    }
    if !hessian {
        return;
    }
    hh.fill(0.0);
    for bi in 0..4 {
        for bj in 0..4 {
            let w = 2.0 * cw[bi] * cw[bj];
            for i in 0..3 {
                hh[(3 * bi + i) * 12 + 3 * bj + i] = w;
            }
        }
    }
    let dot = |x: &[f64; 3], y: &[f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let (dd1, dd2, d12) = (dot(&d1, &d1), dot(&d2, &d2), dot(&d1, &d2));
    let free_s = s > 0.0 && s < 1.0 && dd1 > DEGENERATE_LEN2;
    let free_t = t > 0.0 && t < 1.0 && dd2 > DEGENERATE_LEN2;
    let vs: [f64; 12] = std::array::from_fn(|k| {
        let (b, i) = (k / 3, k % 3);
        2.0 * ([-r[i], r[i], 0.0, 0.0][b] + cw[b] * d1[i])
    });
    let vt: [f64; 12] = std::array::from_fn(|k| {
        let (b, i) = (k / 3, k % 3);
        2.0 * ([0.0, 0.0, r[i], -r[i]][b] - cw[b] * d2[i])
    });
    let mut sub = |v: &[f64; 12], w: &[f64; 12], c: f64| {
        for a in 0..12 {
            for b in 0..12 {
                hh[a * 12 + b] -= c * v[a] * w[b];
            }
        }
    };
    match (free_s, free_t) {
        (true, true) => {
            let (m11, m12, m22) = (2.0 * dd1, -2.0 * d12, 2.0 * dd2);
            let det = m11 * m22 - m12 * m12;
            if det > 0.0 {
                // M⁻¹ = [m22, −m12; −m12, m11] / det.
                sub(&vs, &vs, m22 / det);
                sub(&vs, &vt, -m12 / det);
                sub(&vt, &vs, -m12 / det);
                sub(&vt, &vt, m11 / det);
            }
        }
        (true, false) => sub(&vs, &vs, 1.0 / (2.0 * dd1)),
        (false, true) => sub(&vt, &vt, 1.0 / (2.0 * dd2)),
        (false, false) => {}
    }
}

/// How often a pair of links touched over sampled configurations ([`sample_pair_contacts`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PairContacts {
    /// The two links.
    pub links: (String, String),
    /// Samples at which some body of one touched (exact signed distance ≤ 0) some body of the other.
    pub in_contact: usize,
    /// Samples drawn.
    pub samples: usize,
}

/// The checked link pairs of `geometry` (as `filter` selects them) with how often they touch over
/// `samples` configurations drawn uniformly within the joint ranges of `chain` (unbounded joints in
/// `[−π, π]`), seeded: pairs that never or always touch are candidates for a user's `disabled` list,
/// as MoveIt's setup assistant proposes. Errors when `geometry` is not `chain`'s.
pub fn sample_pair_contacts(
    chain: &crate::model::chain::Chain,
    geometry: &ArmGeometry,
    filter: &PairFilter,
    samples: usize,
    seed: u64,
) -> Result<Vec<PairContacts>> {
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{RngCore, SeedableRng};
    let n = chain.dof();
    if geometry.dof() != n {
        return Err(Error::Dimension { what: "geometry joints", expected: n, got: geometry.dof() });
    }
    let ranges: Vec<(f64, f64)> = chain
        .ranges()
        .into_iter()
        .map(|(lo, hi)| (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI)))
        .collect();
    let pairs = filter.body_pairs(geometry);
    let bodies = geometry.bodies();
    let mut names: Vec<(String, String)> = vec![];
    let index: Vec<usize> = pairs
        .iter()
        .map(|&(x, y)| {
            let key = (bodies[x].link.clone(), bodies[y].link.clone());
            match names.iter().position(|k| *k == key) {
                Some(i) => i,
                None => {
                    names.push(key);
                    names.len() - 1
                }
            }
        })
        .collect();
    let mut counts = vec![0usize; names.len()];
    let mut touched = vec![false; names.len()];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q = vec![0.0; n];
    let mut frames = vec![Frame::default(); n + 1];
    for _ in 0..samples {
        for (v, (lo, hi)) in q.iter_mut().zip(&ranges) {
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            *v = lo + u * (hi - lo);
        }
        crate::kinematics::forward::forward(chain, &q, &mut frames);
        touched.fill(false);
        for (p, &(x, y)) in pairs.iter().enumerate() {
            if !touched[index[p]]
                && placed_signed_distance(&geometry.placed(x, &frames), &geometry.placed(y, &frames)) <= 0.0
            {
                touched[index[p]] = true;
            }
        }
        for (c, t) in counts.iter_mut().zip(&touched) {
            *c += usize::from(*t);
        }
    }
    Ok(names
        .into_iter()
        .zip(counts)
        .map(|(links, in_contact)| PairContacts { links, in_contact, samples })
        .collect())
}

/// Measures the exact self-clearance on the true bodies at every tick: the smallest signed distance
/// over the checked body pairs, with the pair.
#[derive(Debug, Clone)]
pub struct SelfClearanceMonitor {
    geometry: Arc<ArmGeometry>,
    pairs: Vec<(usize, usize)>,
}

impl SelfClearanceMonitor {
    /// The monitor over the body pairs `filter` checks.
    pub fn new(geometry: Arc<ArmGeometry>, filter: &PairFilter) -> Self {
        let pairs = filter.body_pairs(&geometry);
        SelfClearanceMonitor { geometry, pairs }
    }

    /// The checked body pairs.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The smallest signed distance \[m\] over the pairs at `frames`, and the pair (`None` without pairs).
    pub fn self_clearance(&self, frames: &[Frame<f64>]) -> Option<(f64, (usize, usize))> {
        let mut best: Option<(f64, (usize, usize))> = None;
        for &(x, y) in &self.pairs {
            let (px, py): (Placed<'_>, Placed<'_>) =
                (self.geometry.placed(x, frames), self.geometry.placed(y, frames));
            let d = placed_signed_distance(&px, &py);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, (x, y)));
            }
        }
        best
    }

    /// `link_x – link_y` of a body pair ([`ArmGeometry::pair_name`]).
    pub fn pair_name(&self, pair: (usize, usize)) -> String {
        self.geometry.pair_name(pair)
    }
}

impl Monitor for SelfClearanceMonitor {
    fn observe(&mut self, _t: f64, _q: &[f64], frames: &[Frame<f64>], _poses: &[Pose]) -> Observation {
        match self.self_clearance(frames) {
            Some((d, pair)) => {
                Observation { self_clearance: Some(d), self_pair: Some(pair), ..Observation::default() }
            }
            None => Observation::default(),
        }
    }
}
