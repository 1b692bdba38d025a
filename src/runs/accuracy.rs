//! How far to trust the pseudo-distance: a seeded Monte-Carlo study of the margin conventions
//! (`elude accuracy`).
//!
//! For every case (an Appendix A superquadric `S` with its true shape), points `X` are drawn uniformly
//! in the obstacle frame over the box `|xᵢ| ≤ Hᵢ + f·d_s` (`Hᵢ` the true shape's half-extents \[m\],
//! `f` = [`StudyConfig::box_margin_factor`]; planar forms in the plane `z = 0`). For each point the
//! exact signed distance `D(X)` \[m\] to the true shape is computed once, and each margin convention
//! ([`MarginMode`]) gives `h(X) = shift − S_used(X)` (the constraint of eq. 46 at that point, built by
//! [`MarginMode::constraint_surface`], i.e. exactly what the constraints use). Per case and mode:
//!
//! * **false-safe**: `h ≤ 0` (accepted) but `D < d_s` — the constraint lets the point closer than the
//!   margin;
//! * **conservative**: `h > 0` (rejected) but `D > d_s` — free space lost;
//! * the worst (smallest) `D` among accepted points;
//! * Monte-Carlo areas/volumes of the rejected set `h > 0` and of the exact offset `D < d_s`
//!   (m² for planar cases, m³ otherwise).
//!
//! Exact distances: [`crate::avoidance::clearance::ExactShape`] (parry) for cases with a true shape; for shapes
//! without one (ellipse, ellipsoid, cone frustum) the true shape is the superquadric itself and the
//! distance is found by dense sampling of its surface (radial map `ω ↦ ω/γ(ω)`, a fixed angular grid,
//! then a local pattern search refined to 1e-8 rad), reported as the support-map lower bound
//! `n·X − h(n)` along the found axis, so it never exceeds the true distance; see `SampledSurface`.
//! (GJK with the support map, [`crate::avoidance::clearance::SuperquadricShape`], gives the same distances but
//! costs 1–30 ms per point inside this loop because of its overlap fallback.)
//!
//! The random numbers come from a self-contained SplitMix64 generator seeded by
//! [`StudyConfig::seed`]: the same configuration gives the same report, bit for bit.

use std::fmt::Write as _;

use serde::Serialize;

use crate::avoidance::clearance::{Capsule, ExactShape, Placement, SuperquadricShape, TrueShape};
use crate::avoidance::constraint::MarginMode;
use crate::avoidance::obstacle::{Enclosed, Superquadric};
use crate::error::{Error, Result};
use crate::runs::figures::Figure;

/// One shape of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyCase {
    /// A name for reports and figure files.
    pub name: String,
    /// The surface function (true size).
    pub shape: Superquadric,
    /// The true shape (`None`: the superquadric itself).
    pub exact: Option<TrueShape>,
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    /// Seed of the random points.
    pub seed: u64,
    /// Points per case.
    pub samples: usize,
    /// The security margin `d_s` \[m\].
    pub margin: f64,
    /// The sampling box is the true shape's bounding box grown by `box_margin_factor · d_s`.
    pub box_margin_factor: f64,
    /// The margin conventions to compare.
    pub modes: Vec<MarginMode>,
    /// The shapes.
    pub cases: Vec<StudyCase>,
    /// Points kept per case for the scatter plot of `S` against the exact distance.
    pub scatter_points: usize,
}

impl Default for StudyConfig {
    /// The reference study: every Appendix A form, several exponents, 2-D and 3-D, `d_s = 0.2` m (the
    /// paper's margin), 10⁵ points per case, seed 2002.
    fn default() -> Self {
        StudyConfig {
            seed: 2002,
            samples: 100_000,
            margin: 0.2,
            box_margin_factor: 2.0,
            modes: vec![MarginMode::Paper, MarginMode::Inflate, MarginMode::Guaranteed],
            cases: reference_cases(),
            scatter_points: 1500,
        }
    }
}

/// The reference cases: planar circle, ellipse, super-ellipses (the paper's rectangle 0.46 × 0.2 m at
/// powers 2, 4, 8, 16), planar trapezoids; sphere, ellipsoid, box-like superquadrics (powers 2, 4, 8),
/// cylinders (z powers 4, 8), a general superquadric, 3-D trapezoid, pyramid and cone frustum.
pub fn reference_cases() -> Vec<StudyCase> {
    let case = |name: &str, shape: Superquadric, exact: Option<TrueShape>| StudyCase {
        name: name.to_string(),
        shape,
        exact,
    };
    let mut v = vec![
        case("circle", Superquadric::Circle { r: 0.3 }, Some(TrueShape::circle(0.3))),
        case("ellipse", Superquadric::Ellipse { a: 0.5, b: 0.25 }, None),
    ];
    for n in [1, 2, 4, 8] {
        v.push(case(
            &format!("rect_p{}", 2 * n),
            Superquadric::SuperEllipse { a: 0.46, b: 0.2, n },
            Some(TrueShape::rectangle(0.46, 0.2)),
        ));
    }
    for n in [2, 4] {
        let (a, m, d) = (0.4, 0.25, 0.25);
        let pts = trapezoid_points(a, m, d, crate::avoidance::clearance::PLANAR_HALF_HEIGHT);
        v.push(case(
            &format!("trapezoid2d_p{}", 2 * n),
            Superquadric::Trapezoid2d { a, m, d, n },
            Some(TrueShape::ConvexPolyhedron { points: pts }),
        ));
    }
    v.push(case("sphere", Superquadric::Sphere { r: 0.3 }, Some(TrueShape::Ball { radius: 0.3 })));
    v.push(case("ellipsoid", Superquadric::Ellipsoid { a: 0.5, b: 0.3, c: 0.2 }, None));
    for n in [1, 2, 4] {
        v.push(case(
            &format!("box_p{}", 2 * n),
            Superquadric::Even { a: 0.4, b: 0.3, c: 0.2, n },
            Some(TrueShape::Cuboid { half_extents: [0.4, 0.3, 0.2] }),
        ));
    }
    for n in [2, 4] {
        v.push(case(
            &format!("cylinder_p{}", 2 * n),
            Superquadric::Cylindrical { r: 0.25, h: 0.4, n },
            Some(TrueShape::Cylinder { radius: 0.25, half_height: 0.4 }),
        ));
    }
    v.push(case(
        "general_4_6_8",
        Superquadric::General { a: 0.4, b: 0.3, c: 0.2, l: 2, m: 3, n: 4 },
        Some(TrueShape::Cuboid { half_extents: [0.4, 0.3, 0.2] }),
    ));
    v.push(case(
        "trapezoid_p4",
        Superquadric::Trapezoid { a: 0.4, m: 0.25, d: 0.25, c: 0.2, n: 2 },
        Some(TrueShape::ConvexPolyhedron { points: trapezoid_points(0.4, 0.25, 0.25, 0.2) }),
    ));
    let (m1, d1, m2, d2, c) = (-0.3, 0.3, -0.3, 0.25, 0.3);
    let mut pyr = vec![];
    for z in [-c, c] {
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                pyr.push([sx * (m1 * z + d1), sy * (m2 * z + d2), z]);
            }
        }
    }
    v.push(case(
        "pyramid_p4",
        Superquadric::Pyramid { m1, d1, m2, d2, c, n: 2 },
        Some(TrueShape::ConvexPolyhedron { points: pyr }),
    ));
    v.push(case("cone_frustum_p4", Superquadric::Cone { m: -0.3, d: 0.25, c: 0.35, n: 2 }, None));
    v
}

/// The vertices of the trapezoidal prism `|x| ≤ a, |y| ≤ m x + d, |z| ≤ c` \[m\].
fn trapezoid_points(a: f64, m: f64, d: f64, c: f64) -> Vec<[f64; 3]> {
    let mut p = vec![];
    for x in [-a, a] {
        for sy in [-1.0, 1.0] {
            for z in [-c, c] {
                p.push([x, sy * (m * x + d), z]);
            }
        }
    }
    p
}

/// The results of one margin convention on one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeRow {
    /// The convention.
    pub mode: MarginMode,
    /// Points with `h ≤ 0`.
    pub accepted: usize,
    /// Accepted points with exact distance `< d_s`.
    pub false_safe: usize,
    /// `false_safe / samples`.
    pub false_safe_rate: f64,
    /// Rejected points (`h > 0`) with exact distance `> d_s`.
    pub conservative: usize,
    /// `conservative / samples`.
    pub conservative_rate: f64,
    /// `conservative / #(D > d_s)`: the fraction of the truly free sampled space that is rejected.
    pub lost_free_fraction: f64,
    /// The smallest exact distance among accepted points \[m\] (`None` if none accepted).
    pub worst_accepted_clearance: Option<f64>,
    /// Monte-Carlo area (planar, m²) or volume (m³) of the rejected set `h > 0`.
    pub rejected_measure: f64,
    /// Guaranteed mode: the certified scale `k` of the inflated superquadric.
    pub scale: Option<f64>,
    /// Guaranteed mode: how much larger than necessary `k` can be, `bound/lower − 1`.
    pub certified_gap: Option<f64>,
}

/// The results of one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseReport {
    /// Case name.
    pub name: String,
    /// The superquadric form (`kind` of the scenario files).
    pub kind: String,
    /// Planar (2-D) or not.
    pub planar: bool,
    /// The true shape's description, or `"itself"`.
    pub exact: String,
    /// Points drawn.
    pub samples: usize,
    /// Monte-Carlo area/volume of the exact offset `D < d_s` (m² or m³).
    pub offset_measure: f64,
    /// One row per convention.
    pub modes: Vec<ModeRow>,
    /// `(D, S)` pairs for the scatter plot: exact distance \[m\], surface function of the true-size
    /// superquadric (dimensionless).
    pub scatter: Vec<[f64; 2]>,
}

/// The study's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyReport {
    /// The seed used.
    pub seed: u64,
    /// Points per case.
    pub samples: usize,
    /// `d_s` \[m\].
    pub margin: f64,
    /// Per case.
    pub cases: Vec<CaseReport>,
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny deterministic generator, enough for Monte Carlo.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[−h, h]`.
    fn symmetric(&mut self, h: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (2.0 * u - 1.0) * h
    }
}

/// Exact signed distance to the true shape: parry, or the dense-sampling search on the superquadric.
enum Target {
    Parry(ExactShape),
    Sampled(SampledSurface),
}

impl Target {
    fn distance(&self, x: &[f64; 3]) -> f64 {
        match self {
            Target::Parry(s) => {
                s.signed_distance(&Placement::identity(), &Capsule { a: *x, b: *x, radius: 0.0 })
            }
            Target::Sampled(s) => s.signed_distance(x),
        }
    }
}

/// The surface of a superquadric as the radial map `y(ω) = ω/γ(ω)` over polar/azimuth angles (one
/// angle for planar forms), tabulated on a grid; a point's distance is the minimum over the grid,
/// polished by a pattern search in the angles (steps halved down to 1e-8 rad) from the best node.
/// That gives an actual surface point `y`, so `|X − y| ≥ D`; for an outside point the reported
/// distance is the support-map lower bound `n·X − h(n) ≤ D` along `n = (X − y)/|X − y|`
/// (equal to `D` when `y` is the closest point), so a false-safe point is never missed.
struct SampledSurface {
    shape: Superquadric,
    support: SuperquadricShape,
    planar: bool,
    nt: usize,
    np: usize,
    points: Vec<[f64; 3]>,
}

impl SampledSurface {
    fn new(shape: Superquadric) -> Result<Self> {
        let planar = shape.is_planar();
        let (nt, np) = if planar { (1, 4096) } else { (48, 96) };
        let mut points = Vec::with_capacity(nt * np);
        let mut s = SampledSurface {
            shape,
            support: SuperquadricShape::new(&shape)?,
            planar,
            nt,
            np,
            points: vec![],
        };
        for i in 0..nt {
            for j in 0..np {
                points.push(s.point(s.theta(i), s.phi(j)));
            }
        }
        s.points = points;
        Ok(s)
    }

    fn theta(&self, i: usize) -> f64 {
        if self.planar {
            0.5 * std::f64::consts::PI
        } else {
            (i as f64 + 0.5) * std::f64::consts::PI / self.nt as f64
        }
    }

    fn phi(&self, j: usize) -> f64 {
        j as f64 * 2.0 * std::f64::consts::PI / self.np as f64
    }

    fn point(&self, theta: f64, phi: f64) -> [f64; 3] {
        let (st, ct) = theta.sin_cos();
        let u = if self.planar { [phi.cos(), phi.sin(), 0.0] } else { [st * phi.cos(), st * phi.sin(), ct] };
        let g = self.shape.gauge(&u);
        [u[0] / g, u[1] / g, u[2] / g]
    }

    fn signed_distance(&self, x: &[f64; 3]) -> f64 {
        let xx = if self.planar { [x[0], x[1], 0.0] } else { *x };
        let d2 = |p: &[f64; 3]| (p[0] - xx[0]).powi(2) + (p[1] - xx[1]).powi(2) + (p[2] - xx[2]).powi(2);
        let mut best = (f64::INFINITY, 0usize);
        for (k, p) in self.points.iter().enumerate() {
            let d = d2(p);
            if d < best.0 {
                best = (d, k);
            }
        }
        let (mut t, mut p) = (self.theta(best.1 / self.np), self.phi(best.1 % self.np));
        let mut f = best.0;
        let mut step = 2.0 * std::f64::consts::PI / self.np as f64;
        while step > 1e-8 {
            let mut improved = false;
            let dirs: &[(f64, f64)] = if self.planar {
                &[(0.0, 1.0), (0.0, -1.0)]
            } else {
                &[(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)]
            };
            for &(dt, dp) in dirs {
                let (tt, pp) = (t + dt * step, p + dp * step);
                let v = d2(&self.point(tt, pp));
                if v < f {
                    (t, p, f) = (tt, pp, v);
                    improved = true;
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        let d = f.sqrt();
        if self.shape.value(&xx) < 0.0 {
            return -d;
        }
        let y = self.point(t, p);
        let n = [(xx[0] - y[0]) / d, (xx[1] - y[1]) / d, (xx[2] - y[2]) / d];
        if !(d > 0.0 && n.iter().all(|v| v.is_finite())) {
            return 0.0;
        }
        (n[0] * xx[0] + n[1] * xx[1] + n[2] * xx[2] - self.support.support_value(n)).min(d)
    }
}

fn half_extents(case: &StudyCase) -> [f64; 3] {
    match &case.exact {
        None => case.shape.half_extents(),
        Some(TrueShape::Ball { radius }) => [*radius; 3],
        Some(TrueShape::Cuboid { half_extents }) => *half_extents,
        Some(TrueShape::Cylinder { radius, half_height }) | Some(TrueShape::Cone { radius, half_height }) => {
            [*radius, *radius, *half_height]
        }
        Some(TrueShape::ConvexPolyhedron { points }) => {
            let mut h = [0.0f64; 3];
            for p in points {
                for i in 0..3 {
                    h[i] = h[i].max(p[i].abs());
                }
            }
            h
        }
    }
}

fn describe(exact: &Option<TrueShape>) -> String {
    match exact {
        None => "itself".into(),
        Some(TrueShape::Ball { radius }) => format!("ball r={radius}"),
        Some(TrueShape::Cuboid { half_extents: h }) => format!("box {}x{}x{}", h[0], h[1], h[2]),
        Some(TrueShape::Cylinder { radius, half_height }) => format!("cylinder r={radius} hh={half_height}"),
        Some(TrueShape::Cone { radius, half_height }) => format!("cone r={radius} hh={half_height}"),
        Some(TrueShape::ConvexPolyhedron { points }) => format!("polyhedron ({} points)", points.len()),
    }
}

/// Runs the study. Deterministic: the same configuration gives the same report. Prints nothing.
///
/// Errors: an invalid margin, sample count, case shape or true shape, or a shape a mode cannot handle
/// (e.g. a non-convex taper with [`MarginMode::Guaranteed`]).
pub fn study(config: &StudyConfig) -> Result<StudyReport> {
    let ds = config.margin;
    if !(ds.is_finite() && ds > 0.0) {
        return Err(Error::parameter("study margin", ds, "a finite margin d_s > 0 [m]"));
    }
    if config.samples == 0 {
        return Err(Error::parameter("study samples", 0, "at least one sample per case"));
    }
    if !(config.box_margin_factor.is_finite() && config.box_margin_factor >= 1.0) {
        return Err(Error::parameter("box_margin_factor", config.box_margin_factor, "a finite factor >= 1"));
    }
    let mut cases = Vec::with_capacity(config.cases.len());
    for (ci, case) in config.cases.iter().enumerate() {
        case.shape.validate()?;
        let planar = case.shape.is_planar();
        let target = match &case.exact {
            Some(t) => Target::Parry(ExactShape::new(t)?),
            None => Target::Sampled(SampledSurface::new(case.shape)?),
        };
        let mut used = Vec::with_capacity(config.modes.len());
        for &mode in &config.modes {
            // The guaranteed surface is `MarginMode::constraint_surface`'s, i.e. the fit's shape.
            let (s, shift, scale) = if mode == MarginMode::Guaranteed {
                let enclosed = case.exact.as_ref().map_or(Enclosed::Itself, Enclosed::Exact);
                let fit = case.shape.enclosing_offset(enclosed, ds)?;
                (fit.shape, 0.0, Some((fit.scale, fit.gap())))
            } else {
                let (s, shift) = mode.constraint_surface(&case.shape, ds, case.exact.as_ref())?;
                (s, shift, None)
            };
            used.push((mode, s, shift, scale));
        }
        let h = half_extents(case);
        let ext = |i: usize| h[i] + config.box_margin_factor * ds;
        let measure = if planar { 4.0 * ext(0) * ext(1) } else { 8.0 * ext(0) * ext(1) * ext(2) };
        let mut rng = SplitMix64(config.seed ^ (ci as u64 + 1).wrapping_mul(0xA24B_AED4_963E_E407));
        let m = used.len();
        let (mut accepted, mut false_safe, mut conservative, mut rejected) =
            (vec![0; m], vec![0; m], vec![0; m], vec![0; m]);
        let mut worst = vec![f64::INFINITY; m];
        let (mut free, mut inside_offset) = (0usize, 0usize);
        let mut scatter = vec![];
        for k in 0..config.samples {
            let x = [
                rng.symmetric(ext(0)),
                rng.symmetric(ext(1)),
                if planar { 0.0 } else { rng.symmetric(ext(2)) },
            ];
            let d = target.distance(&x);
            if d > ds {
                free += 1;
            }
            if d < ds {
                inside_offset += 1;
            }
            if k < config.scatter_points {
                scatter.push([d, case.shape.value(&x)]);
            }
            for (i, (_, s, shift, _)) in used.iter().enumerate() {
                let hv = shift - s.value(&x);
                if hv <= 0.0 {
                    accepted[i] += 1;
                    false_safe[i] += usize::from(d < ds);
                    worst[i] = worst[i].min(d);
                } else {
                    rejected[i] += 1;
                    conservative[i] += usize::from(d > ds);
                }
            }
        }
        let n = config.samples as f64;
        let modes = used
            .iter()
            .enumerate()
            .map(|(i, (mode, _, _, scale))| ModeRow {
                mode: *mode,
                accepted: accepted[i],
                false_safe: false_safe[i],
                false_safe_rate: false_safe[i] as f64 / n,
                conservative: conservative[i],
                conservative_rate: conservative[i] as f64 / n,
                lost_free_fraction: if free > 0 { conservative[i] as f64 / free as f64 } else { 0.0 },
                worst_accepted_clearance: worst[i].is_finite().then_some(worst[i]),
                rejected_measure: measure * rejected[i] as f64 / n,
                scale: scale.map(|s| s.0),
                certified_gap: scale.map(|s| s.1),
            })
            .collect();
        cases.push(CaseReport {
            name: case.name.clone(),
            kind: case.shape.kind().into(),
            planar,
            exact: describe(&case.exact),
            samples: config.samples,
            offset_measure: measure * inside_offset as f64 / n,
            modes,
            scatter,
        });
    }
    Ok(StudyReport { seed: config.seed, samples: config.samples, margin: ds, cases })
}

fn mode_name(m: MarginMode) -> &'static str {
    match m {
        MarginMode::Paper => "paper",
        MarginMode::Inflate => "inflate",
        MarginMode::Guaranteed => "guaranteed",
    }
}

impl StudyReport {
    /// A fixed-width text table: one line per case and mode.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "accuracy study: {} points per case, d_s = {} m, seed {}\n\
             false_safe: h <= 0 but exact distance < d_s; conservative: h > 0 but exact distance > d_s",
            self.samples, self.margin, self.seed
        );
        let _ = writeln!(
            s,
            "{:<18} {:<10} {:>9} {:>11} {:>9} {:>10} {:>10} {:>12} {:>10} {:>10} {:>8}",
            "case",
            "mode",
            "accepted",
            "false_safe",
            "fs_rate",
            "conserv",
            "lost_free",
            "worst_acc_m",
            "rejected",
            "offset",
            "scale"
        );
        for c in &self.cases {
            for r in &c.modes {
                let _ = writeln!(
                    s,
                    "{:<18} {:<10} {:>9} {:>11} {:>9.5} {:>10} {:>10.4} {:>12} {:>10.4} {:>10.4} {:>8} {:>9}",
                    c.name,
                    mode_name(r.mode),
                    r.accepted,
                    r.false_safe,
                    r.false_safe_rate,
                    r.conservative,
                    r.lost_free_fraction,
                    r.worst_accepted_clearance.map_or("-".into(), |w| format!("{w:.5}")),
                    r.rejected_measure,
                    c.offset_measure,
                    r.scale.map_or("-".into(), |k| format!("{k:.5}")),
                    r.certified_gap.map_or("-".into(), |g| format!("{g:.1e}")),
                );
            }
        }
        s
    }

    /// The report as pretty JSON (`accuracy.json`).
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::parameter("accuracy report", e, "serialisable"))
    }

    /// One scatter plot per case: `S(X)` of the true-size superquadric against the exact distance
    /// `D(X)` \[m\], with the margin `d_s` marked (`accuracy_<case>.svg`).
    pub fn figures(&self) -> Vec<Figure> {
        self.cases
            .iter()
            .map(|c| Figure {
                file: format!("accuracy_{}.svg", c.name),
                svg: scatter_svg(&c.name, self.margin, &c.scatter),
            })
            .collect()
    }
}

/// A minimal SVG scatter plot of `(D, S)` points with axes, ticks and the line `D = d_s`.
fn scatter_svg(title: &str, ds: f64, pts: &[[f64; 2]]) -> String {
    let (w, h, l, r, t, b) = (640.0, 480.0, 70.0, 20.0, 40.0, 50.0);
    let fin = |v: f64| v.is_finite();
    let xs = pts.iter().map(|p| p[0]).filter(|v| fin(*v));
    let ys = pts.iter().map(|p| p[1]).filter(|v| fin(*v));
    let (mut x0, mut x1) = xs.fold((0.0f64, ds), |(a, b), v| (a.min(v), b.max(v)));
    let (mut y0, mut y1) = ys.fold((-1.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    y1 = y1.min(50.0);
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let padx = 0.03 * (x1 - x0);
    let pady = 0.03 * (y1 - y0);
    x0 -= padx;
    x1 += padx;
    y0 -= pady;
    y1 += pady;
    let px = |x: f64| l + (x - x0) / (x1 - x0) * (w - l - r);
    let py = |y: f64| h - b - (y.min(y1) - y0) / (y1 - y0) * (h - t - b);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"24\" font-family=\"sans-serif\" font-size=\"16\" text-anchor=\"middle\">{title}: S(X) against exact distance</text>\n",
        w / 2.0
    );
    let _ = writeln!(
        s,
        "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
        w - l - r,
        h - t - b
    );
    for i in 0..=5 {
        let xv = x0 + (x1 - x0) * i as f64 / 5.0;
        let yv = y0 + (y1 - y0) * i as f64 / 5.0;
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"middle\">{xv:.2}</text>\n\
             <text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">{yv:.2}</text>",
            px(xv),
            h - b + 16.0,
            l - 6.0,
            py(yv) + 4.0
        );
    }
    let _ = writeln!(
        s,
        "<line x1=\"{0:.1}\" y1=\"{t}\" x2=\"{0:.1}\" y2=\"{1}\" stroke=\"red\" stroke-dasharray=\"4 3\"/>\n\
         <line x1=\"{l}\" y1=\"{2:.1}\" x2=\"{3}\" y2=\"{2:.1}\" stroke=\"gray\" stroke-dasharray=\"2 3\"/>",
        px(ds),
        h - b,
        py(0.0),
        w - r
    );
    for p in pts.iter().filter(|p| fin(p[0]) && fin(p[1])) {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"1.5\" fill=\"steelblue\" fill-opacity=\"0.6\"/>",
            px(p[0]),
            py(p[1])
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"13\" text-anchor=\"middle\">exact distance D [m] (red: d_s = {ds} m)</text>\n\
         <text x=\"16\" y=\"{}\" font-family=\"sans-serif\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">S(X) (dimensionless)</text>\n</svg>",
        (l + w - r) / 2.0,
        h - 12.0,
        (t + h - b) / 2.0,
        (t + h - b) / 2.0
    );
    s
}
