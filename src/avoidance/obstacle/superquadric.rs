//! Superquadric surface functions (paper eqs. 34–36 and Appendix A) and the quadric closest point on
//! a link (eqs. 39–45).
//!
//! Every shape is stated in its own **obstacle frame** (origin at the shape's centre, axes along its
//! principal axes; metres). A surface function `S` is dimensionless and satisfies eq. 36:
//! `S < 0` strictly inside the solid, `S = 0` on its surface, `S > 0` outside. The robot points are
//! brought into the obstacle frame by [`crate::avoidance::obstacle::motion::Pose::to_local`] first.
//!
//! [`Superquadric::surface`] is written once over the generic [`Scalar`] with plain arithmetic and
//! integer powers (`powi`), so the same code gives values (`f64`), first derivatives ([`Dual64`]) and
//! second derivatives ([`HyperDual64`]) of `S` composed with the robot kinematics.
//!
//! **Exponents** are positive integers `n ≥ 1` entering as the even powers `2n` (so every term is
//! non-negative and smooth); `n` is at most [`MAX_EXPONENT_N`]. Planar forms ([`Superquadric::Ellipse`],
//! [`Superquadric::Circle`], [`Superquadric::SuperEllipse`], [`Superquadric::Trapezoid2d`]) are meant
//! for arms moving in the plane `z = 0` and ignore `z`: in 3-D they describe an infinite prism along
//! the obstacle frame's z axis.
//!
//! **Convexity.** The pseudo-distance of eq. 44 (closest point on a link) assumes a convex shape. Every
//! untapered form with exponents `2n ≥ 2` is convex: `S + 1` is a sum of convex functions of one
//! coordinate each, so the sublevel set `S ≤ 0` is convex. The tapered forms are convex only when the
//! taper is gentle enough; see [`Superquadric::is_convex`].
//!
//! [`Dual64`]: crate::scalar::Dual64
//! [`HyperDual64`]: crate::scalar::HyperDual64

use crate::error::{Error, Result};
use crate::scalar::{Mat3, Scalar, Vec3, c};

/// The largest `n` accepted for an exponent `2n` (so the largest power is 128): beyond this, `(x/a)^{2n}`
/// overflows `f64` for points a few semi-axes away, and the shape is a box to within rounding anyway.
pub const MAX_EXPONENT_N: u32 = 64;

/// A superquadric surface function `S(x, y, z)` of Appendix A, in its obstacle frame.
///
/// Semi-axes and taper offsets are in metres, taper slopes `m` are dimensionless, exponents are the
/// positive integers `n` of the powers `2n`. Parameters are checked by [`Superquadric::validate`], not
/// by [`Superquadric::surface`] (the hot path).
///
/// In a TOML or JSON scenario file a shape is a table tagged by `kind`, e.g.
/// `{ kind = "super_ellipse", a = 0.66, b = 0.4, n = 4 }`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Superquadric {
    /// Ellipsoid (Appendix A, first form): `S = (x/a)² + (y/b)² + (z/c)² − 1`.
    Ellipsoid {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Semi-axis along y \[m\].
        b: f64,
        /// Semi-axis along z \[m\].
        c: f64,
    },
    /// Sphere of radius `r`: `S = (x² + y² + z²)/r² − 1` (the ellipsoid with `a = b = c = r`).
    Sphere {
        /// Radius \[m\].
        r: f64,
    },
    /// Box-like superquadric with equal exponents (Appendix A, second form):
    /// `S = (x/a)^{2n} + (y/b)^{2n} + (z/c)^{2n} − 1`. Inscribed in the box `|x| ≤ a, |y| ≤ b, |z| ≤ c`.
    Even {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Semi-axis along y \[m\].
        b: f64,
        /// Semi-axis along z \[m\].
        c: f64,
        /// Exponent index: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
    /// Cylinder-like superquadric of axis z (Appendix A, third form):
    /// `S = (x/r)² + (y/r)² + (z/h)^{2n} − 1`.
    Cylindrical {
        /// Radius \[m\].
        r: f64,
        /// Half-height along z \[m\].
        h: f64,
        /// Exponent index of the z term: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
    /// General superquadric (Appendix A, fourth form):
    /// `S = (x/a)^{2l} + (y/b)^{2m} + (z/c)^{2n} − 1`.
    General {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Semi-axis along y \[m\].
        b: f64,
        /// Semi-axis along z \[m\].
        c: f64,
        /// Exponent index of the x term (power `2l`, `l ≥ 1`).
        l: u32,
        /// Exponent index of the y term (power `2m`, `m ≥ 1`).
        m: u32,
        /// Exponent index of the z term (power `2n`, `n ≥ 1`).
        n: u32,
    },
    /// Trapezoid (prism of trapezoidal section; Appendix A, fifth form):
    /// `S = (x/a)^{2n} + (y/(m x + d))^{2n} + (z/c)^{2n} − 1`. The y half-width `m x + d` varies
    /// linearly along x; it must stay positive over `|x| ≤ a`, i.e. `d > |m| a`.
    Trapezoid {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Slope of the y half-width along x (dimensionless).
        m: f64,
        /// y half-width at `x = 0` \[m\].
        d: f64,
        /// Semi-axis along z \[m\].
        c: f64,
        /// Exponent index: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
    /// Pyramid (frustum; Appendix A, sixth form):
    /// `S = (x/(m1 z + d1))^{2n} + (y/(m2 z + d2))^{2n} + (z/c)^{2n} − 1`. Both half-widths vary
    /// linearly along z and must stay positive over `|z| ≤ c`: `d1 > |m1| c`, `d2 > |m2| c`.
    Pyramid {
        /// Slope of the x half-width along z (dimensionless).
        m1: f64,
        /// x half-width at `z = 0` \[m\].
        d1: f64,
        /// Slope of the y half-width along z (dimensionless).
        m2: f64,
        /// y half-width at `z = 0` \[m\].
        d2: f64,
        /// Semi-axis along z \[m\].
        c: f64,
        /// Exponent index: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
    /// Cone (frustum of revolution about z; Appendix A, seventh form):
    /// `S = (x/(m z + d))² + (y/(m z + d))² + (z/c)^{2n} − 1`. The radius `m z + d` must stay positive
    /// over `|z| ≤ c`: `d > |m| c`.
    Cone {
        /// Slope of the radius along z (dimensionless).
        m: f64,
        /// Radius at `z = 0` \[m\].
        d: f64,
        /// Semi-axis along z \[m\].
        c: f64,
        /// Exponent index of the z term: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
    /// Planar ellipse (z ignored): `S = (x/a)² + (y/b)² − 1`.
    Ellipse {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Semi-axis along y \[m\].
        b: f64,
    },
    /// Planar circle of radius `r` (z ignored): `S = (x² + y²)/r² − 1` (the paper's circular obstacle).
    Circle {
        /// Radius \[m\].
        r: f64,
    },
    /// Planar super-ellipse (z ignored): `S = (x/a)^{2n} + (y/b)^{2n} − 1`. The paper's rectangle
    /// (eq. 58) is `n = 4` (power 8); it is inscribed in the rectangle `|x| ≤ a, |y| ≤ b`.
    SuperEllipse {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Semi-axis along y \[m\].
        b: f64,
        /// Exponent index: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
    /// Planar trapezoid (z ignored): `S = (x/a)^{2n} + (y/(m x + d))^{2n} − 1`, with `d > |m| a`.
    Trapezoid2d {
        /// Semi-axis along x \[m\].
        a: f64,
        /// Slope of the y half-width along x (dimensionless).
        m: f64,
        /// y half-width at `x = 0` \[m\].
        d: f64,
        /// Exponent index: the power is `2n`, `n ≥ 1`.
        n: u32,
    },
}

/// The even power `2n` as the `i32` of `powi` (clamped to [`MAX_EXPONENT_N`] for unvalidated input).
#[inline(always)]
fn even(n: u32) -> i32 {
    (2 * n.min(MAX_EXPONENT_N)) as i32
}

/// `n` clamped to [`MAX_EXPONENT_N`] (for unvalidated input), the half of the even power `2n`.
#[inline(always)]
fn half(n: u32) -> u32 {
    n.min(MAX_EXPONENT_N)
}

/// `u^{2n}` by repeated squaring of `u²`: plain products, so derivative parts follow exactly and no
/// libm/compiler-rt `powi` call is made (at most `2·log₂(n) + 2` products).
#[inline(always)]
fn pow_even<T: Scalar>(u: T, n: u32) -> T {
    let mut base = u * u;
    let mut acc = T::one();
    let mut e = n;
    loop {
        if e & 1 == 1 {
            acc *= base;
        }
        e >>= 1;
        if e == 0 {
            return acc;
        }
        base = base * base;
    }
}

/// `u²`.
#[inline(always)]
fn sq<T: Scalar>(u: T) -> T {
    u * u
}

impl Superquadric {
    /// The surface function `S(X)` at the point `X = (x, y, z)` given in the **obstacle frame** \[m\]:
    /// negative inside, zero on the surface, positive outside (eq. 36). Dimensionless.
    ///
    /// Generic over [`Scalar`], so that it can be differentiated twice through the kinematics. Parameters
    /// are not checked here (see [`Superquadric::validate`]). For tapered forms the function is singular
    /// on the plane where the taper vanishes (e.g. `m x + d = 0`), which lies outside the shape's extent
    /// when the parameters are valid: there `S` is `+∞` (or NaN on the line where the numerator vanishes
    /// too). Planar forms ignore `x[2]`.
    #[inline]
    pub fn surface<T: Scalar>(&self, x: &Vec3<T>) -> T {
        let one = T::one();
        match *self {
            Superquadric::Ellipsoid { a, b, c } => sq(x[0] / a) + sq(x[1] / b) + sq(x[2] / c) - one,
            Superquadric::Sphere { r } => (sq(x[0]) + sq(x[1]) + sq(x[2])) / (r * r) - one,
            Superquadric::Even { a, b, c, n } => {
                let p = half(n);
                pow_even(x[0] / a, p) + pow_even(x[1] / b, p) + pow_even(x[2] / c, p) - one
            }
            Superquadric::Cylindrical { r, h, n } => {
                (sq(x[0]) + sq(x[1])) / (r * r) + pow_even(x[2] / h, half(n)) - one
            }
            Superquadric::General { a, b, c, l, m, n } => {
                pow_even(x[0] / a, half(l)) + pow_even(x[1] / b, half(m)) + pow_even(x[2] / c, half(n)) - one
            }
            Superquadric::Trapezoid { a, m, d, c, n } => {
                let p = half(n);
                let w = x[0] * m + d;
                pow_even(x[0] / a, p) + pow_even(x[1] / w, p) + pow_even(x[2] / c, p) - one
            }
            Superquadric::Pyramid { m1, d1, m2, d2, c, n } => {
                let p = half(n);
                let w1 = x[2] * m1 + d1;
                let w2 = x[2] * m2 + d2;
                pow_even(x[0] / w1, p) + pow_even(x[1] / w2, p) + pow_even(x[2] / c, p) - one
            }
            Superquadric::Cone { m, d, c, n } => {
                let w = x[2] * m + d;
                (sq(x[0]) + sq(x[1])) / sq(w) + pow_even(x[2] / c, half(n)) - one
            }
            Superquadric::Ellipse { a, b } => sq(x[0] / a) + sq(x[1] / b) - one,
            Superquadric::Circle { r } => (sq(x[0]) + sq(x[1])) / (r * r) - one,
            Superquadric::SuperEllipse { a, b, n } => {
                let p = half(n);
                pow_even(x[0] / a, p) + pow_even(x[1] / b, p) - one
            }
            Superquadric::Trapezoid2d { a, m, d, n } => {
                let p = half(n);
                let w = x[0] * m + d;
                pow_even(x[0] / a, p) + pow_even(x[1] / w, p) - one
            }
        }
    }

    /// The surface function at a point of the obstacle frame given as `f64` (shorthand for
    /// [`Superquadric::surface`]).
    pub fn value(&self, x: &[f64; 3]) -> f64 {
        self.surface(x)
    }

    /// The variant's name as written in scenario files (`"ellipsoid"`, `"super_ellipse"`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Superquadric::Ellipsoid { .. } => "ellipsoid",
            Superquadric::Sphere { .. } => "sphere",
            Superquadric::Even { .. } => "even",
            Superquadric::Cylindrical { .. } => "cylindrical",
            Superquadric::General { .. } => "general",
            Superquadric::Trapezoid { .. } => "trapezoid",
            Superquadric::Pyramid { .. } => "pyramid",
            Superquadric::Cone { .. } => "cone",
            Superquadric::Ellipse { .. } => "ellipse",
            Superquadric::Circle { .. } => "circle",
            Superquadric::SuperEllipse { .. } => "super_ellipse",
            Superquadric::Trapezoid2d { .. } => "trapezoid2d",
        }
    }

    /// Whether the form is planar (ignores z): ellipse, circle, super-ellipse, planar trapezoid.
    pub fn is_planar(&self) -> bool {
        matches!(
            self,
            Superquadric::Ellipse { .. }
                | Superquadric::Circle { .. }
                | Superquadric::SuperEllipse { .. }
                | Superquadric::Trapezoid2d { .. }
        )
    }

    /// Half-extents `[hx, hy, hz]` \[m\] of an axis-aligned box of the obstacle frame containing the
    /// shape (tight for untapered forms; for tapers the largest half-width, e.g. `d + |m| a`). Planar
    /// forms return `hz = +∞` (they are prisms along z).
    pub fn half_extents(&self) -> [f64; 3] {
        let inf = f64::INFINITY;
        match *self {
            Superquadric::Ellipsoid { a, b, c } | Superquadric::Even { a, b, c, .. } => [a, b, c],
            Superquadric::General { a, b, c, .. } => [a, b, c],
            Superquadric::Sphere { r } => [r, r, r],
            Superquadric::Cylindrical { r, h, .. } => [r, r, h],
            Superquadric::Trapezoid { a, m, d, c, .. } => [a, d + m.abs() * a, c],
            Superquadric::Pyramid { m1, d1, m2, d2, c, .. } => [d1 + m1.abs() * c, d2 + m2.abs() * c, c],
            Superquadric::Cone { m, d, c, .. } => [d + m.abs() * c, d + m.abs() * c, c],
            Superquadric::Ellipse { a, b } | Superquadric::SuperEllipse { a, b, .. } => [a, b, inf],
            Superquadric::Circle { r } => [r, r, inf],
            Superquadric::Trapezoid2d { a, m, d, .. } => [a, d + m.abs() * a, inf],
        }
    }

    /// Checks the parameters: every semi-axis, radius and taper offset finite and `> 0`, slopes finite,
    /// exponent indices `1 ≤ n ≤` [`MAX_EXPONENT_N`], and every tapered half-width positive over the
    /// shape's extent — `d > |m| a` for the trapezoids (over `|x| ≤ a`), `d1 > |m1| c` and `d2 > |m2| c`
    /// for the pyramid and `d > |m| c` for the cone (over `|z| ≤ c`). Otherwise the surface is not a
    /// closed surface around the origin (the taper changes sign and `S` is singular inside).
    ///
    /// Errors are [`Error::Parameter`] naming the variant and field (`"trapezoid.d"`).
    pub fn validate(&self) -> Result<()> {
        let kind = self.kind();
        let positive = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::parameter(format!("{kind}.{name}"), v, "a finite length > 0 [m]"))
            }
        };
        let finite = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::parameter(format!("{kind}.{name}"), v, "a finite slope"))
            }
        };
        let exponent = |name: &str, n: u32| -> Result<()> {
            if (1..=MAX_EXPONENT_N).contains(&n) {
                Ok(())
            } else {
                Err(Error::parameter(
                    format!("{kind}.{name}"),
                    n,
                    format!(
                        "an integer exponent index 1 ≤ {name} ≤ {MAX_EXPONENT_N} (the power is 2·{name})"
                    ),
                ))
            }
        };
        // `d − |m|·extent > 0`: the half-width m·s + d stays positive for |s| ≤ extent.
        let taper = |dname: &str, d: f64, m: f64, ext_name: &str, ext: f64| -> Result<()> {
            if d - m.abs() * ext > 0.0 {
                Ok(())
            } else {
                Err(Error::parameter(
                    format!("{kind}.{dname}"),
                    d,
                    format!(
                        "the tapered half-width must stay positive over the shape: need {dname} > |slope|·{ext_name} = {}",
                        m.abs() * ext
                    ),
                ))
            }
        };
        match *self {
            Superquadric::Ellipsoid { a, b, c } => {
                positive("a", a)?;
                positive("b", b)?;
                positive("c", c)
            }
            Superquadric::Sphere { r } | Superquadric::Circle { r } => positive("r", r),
            Superquadric::Even { a, b, c, n } => {
                positive("a", a)?;
                positive("b", b)?;
                positive("c", c)?;
                exponent("n", n)
            }
            Superquadric::Cylindrical { r, h, n } => {
                positive("r", r)?;
                positive("h", h)?;
                exponent("n", n)
            }
            Superquadric::General { a, b, c, l, m, n } => {
                positive("a", a)?;
                positive("b", b)?;
                positive("c", c)?;
                exponent("l", l)?;
                exponent("m", m)?;
                exponent("n", n)
            }
            Superquadric::Trapezoid { a, m, d, c, n } => {
                positive("a", a)?;
                finite("m", m)?;
                positive("d", d)?;
                positive("c", c)?;
                exponent("n", n)?;
                taper("d", d, m, "a", a)
            }
            Superquadric::Pyramid { m1, d1, m2, d2, c, n } => {
                finite("m1", m1)?;
                positive("d1", d1)?;
                finite("m2", m2)?;
                positive("d2", d2)?;
                positive("c", c)?;
                exponent("n", n)?;
                taper("d1", d1, m1, "c", c)?;
                taper("d2", d2, m2, "c", c)
            }
            Superquadric::Cone { m, d, c, n } => {
                finite("m", m)?;
                positive("d", d)?;
                positive("c", c)?;
                exponent("n", n)?;
                taper("d", d, m, "c", c)
            }
            Superquadric::Ellipse { a, b } => {
                positive("a", a)?;
                positive("b", b)
            }
            Superquadric::SuperEllipse { a, b, n } => {
                positive("a", a)?;
                positive("b", b)?;
                exponent("n", n)
            }
            Superquadric::Trapezoid2d { a, m, d, n } => {
                positive("a", a)?;
                finite("m", m)?;
                positive("d", d)?;
                exponent("n", n)?;
                taper("d", d, m, "a", a)
            }
        }
    }

    /// Whether the solid `S ≤ 0` is convex (parameters are first checked by
    /// [`Superquadric::validate`]; invalid parameters give `false`).
    ///
    /// - Untapered forms (ellipsoid, sphere, even, cylindrical, general, ellipse, circle,
    ///   super-ellipse): always convex, since every power `2n ≥ 2`.
    /// - Tapered forms: with `κ = |m|·extent / d` the relative taper (`extent` = `a` for trapezoids,
    ///   `c` for the pyramid and cone; validity is `κ < 1`), the solid is `|w| ≤ d (1 + κ s) ψ(s)` along
    ///   the tapered coordinate, which is convex iff that half-width profile is concave:
    ///   - planar trapezoid, power `p = 2n`: `ψ = (1 − s^p)^{1/p}`, convex iff
    ///     `κ ≤ (p − 1)·2^{1/p} / p` (`1/√2` for `p = 2`, → 1 as `p → ∞`). Exact.
    ///   - cone: the radius profile is `(m z + d)(1 − (z/c)^p)^{1/2}`; convex iff
    ///     `A(s) + κ s (2(1 − s^p) + A(s)) ≥ 0` on `[0, 1]`, `A = (p − 1) − (p/2 − 1) s^p` (checked
    ///     numerically on a fine grid). Exact (solid of revolution).
    ///   - 3-D trapezoid and pyramid: the planar-trapezoid condition on each tapered pair (`m, a, d`;
    ///     `m1, c, d1`; `m2, c, d2`). It is necessary (it is the condition on the central sections
    ///     `z = 0`, resp. `y = 0` and `x = 0`) and exact for the pyramid when `m1/d1 = m2/d2`; for the
    ///     3-D trapezoid and a pyramid with unequal relative tapers it is **not proven sufficient**.
    pub fn is_convex(&self) -> bool {
        if self.validate().is_err() {
            return false;
        }
        let planar_ok = |m: f64, ext: f64, d: f64, n: u32| {
            let p = even(n) as f64;
            m.abs() * ext / d <= (p - 1.0) * 2f64.powf(1.0 / p) / p
        };
        match *self {
            Superquadric::Trapezoid { a, m, d, n, .. } | Superquadric::Trapezoid2d { a, m, d, n } => {
                planar_ok(m, a, d, n)
            }
            Superquadric::Pyramid { m1, d1, m2, d2, c, n } => {
                planar_ok(m1, c, d1, n) && planar_ok(m2, c, d2, n)
            }
            Superquadric::Cone { m, d, c, n } => {
                let kappa = m.abs() * c / d;
                let p = even(n);
                let pf = p as f64;
                (1..2000).all(|i| {
                    let s = i as f64 / 2000.0;
                    let sp = s.powi(p);
                    let a = (pf - 1.0) - (pf / 2.0 - 1.0) * sp;
                    a - kappa * s * (2.0 * (1.0 - sp) + a) >= 0.0
                })
            }
            _ => true,
        }
    }

    /// The shape with a metric margin `ds ≥ 0` \[m\]: every semi-axis, radius, half-height and taper
    /// offset `d` increased by `ds` (slopes and exponents unchanged). The result is validated.
    ///
    /// This replaces the paper's `−S + d_s²` margin of eq. 37, which adds metres squared to a
    /// dimensionless `S` (see the paper notes). What it guarantees:
    /// - sphere and circle: the inflated surface is **exactly** the `ds`-offset surface (every point at
    ///   distance `ds` outside the original lies on it);
    /// - other shapes: the two surfaces are `ds` apart along the principal axes (at the axis
    ///   intercepts), but only approximately elsewhere — the offset surface can stick out of the
    ///   inflated one (e.g. an ellipse with `a = 2, b = 1, ds = 1` at 45°);
    /// - powers `> 2` (box-like shapes): a superquadric is inscribed in its bounding box and touches it
    ///   only at the axis intercepts, so the corners of a true box obstacle stick out of its
    ///   superquadric, and the `ds`-offset of the box is not covered by the inflated one either: for the
    ///   paper's rectangle (half-extents 0.46 × 0.2, `ds = 0.2`, power 8) the point `(0.66, 0.2)`, at
    ///   distance 0.2 from the rectangle, lies outside the inflated superquadric.
    ///
    /// For a guaranteed clearance, check exact distances (`crate::avoidance::clearance`).
    pub fn inflated(&self, ds: f64) -> Result<Superquadric> {
        if !(ds.is_finite() && ds >= 0.0) {
            return Err(Error::parameter("ds", ds, "a finite margin ≥ 0 [m]"));
        }
        let out = match *self {
            Superquadric::Ellipsoid { a, b, c } => {
                Superquadric::Ellipsoid { a: a + ds, b: b + ds, c: c + ds }
            }
            Superquadric::Sphere { r } => Superquadric::Sphere { r: r + ds },
            Superquadric::Even { a, b, c, n } => Superquadric::Even { a: a + ds, b: b + ds, c: c + ds, n },
            Superquadric::Cylindrical { r, h, n } => Superquadric::Cylindrical { r: r + ds, h: h + ds, n },
            Superquadric::General { a, b, c, l, m, n } => {
                Superquadric::General { a: a + ds, b: b + ds, c: c + ds, l, m, n }
            }
            Superquadric::Trapezoid { a, m, d, c, n } => {
                Superquadric::Trapezoid { a: a + ds, m, d: d + ds, c: c + ds, n }
            }
            Superquadric::Pyramid { m1, d1, m2, d2, c, n } => {
                Superquadric::Pyramid { m1, d1: d1 + ds, m2, d2: d2 + ds, c: c + ds, n }
            }
            Superquadric::Cone { m, d, c, n } => Superquadric::Cone { m, d: d + ds, c: c + ds, n },
            Superquadric::Ellipse { a, b } => Superquadric::Ellipse { a: a + ds, b: b + ds },
            Superquadric::Circle { r } => Superquadric::Circle { r: r + ds },
            Superquadric::SuperEllipse { a, b, n } => Superquadric::SuperEllipse { a: a + ds, b: b + ds, n },
            Superquadric::Trapezoid2d { a, m, d, n } => {
                Superquadric::Trapezoid2d { a: a + ds, m, d: d + ds, n }
            }
        };
        out.validate()?;
        Ok(out)
    }

    /// The quadric form `S(X) = XᵀQX + BᵀX + C` (eqs. 39–40) of the quadric variants, in the obstacle
    /// frame: ellipsoid and sphere `Q = diag(1/a², 1/b², 1/c²)`, ellipse and circle
    /// `Q = diag(1/a², 1/b², 0)` (z ignored), `B = 0`, `C = −1`. `None` for the other forms (their
    /// closest point on a link has no closed form; use chosen points, eq. 46).
    pub fn quadric(&self) -> Option<Quadric> {
        let diag = |qx: f64, qy: f64, qz: f64| Quadric {
            q: [[qx, 0.0, 0.0], [0.0, qy, 0.0], [0.0, 0.0, qz]],
            b: [0.0; 3],
            c: -1.0,
        };
        match *self {
            Superquadric::Ellipsoid { a, b, c } => Some(diag(1.0 / (a * a), 1.0 / (b * b), 1.0 / (c * c))),
            Superquadric::Sphere { r } => Some(diag(1.0 / (r * r), 1.0 / (r * r), 1.0 / (r * r))),
            Superquadric::Ellipse { a, b } => Some(diag(1.0 / (a * a), 1.0 / (b * b), 0.0)),
            Superquadric::Circle { r } => Some(diag(1.0 / (r * r), 1.0 / (r * r), 0.0)),
            _ => None,
        }
    }
}

/// A quadric surface function `S(X) = XᵀQX + BᵀX + C` (eqs. 39–40), `X` in metres, `S` dimensionless.
///
/// `Q` is symmetric positive semi-definite for the shapes built by [`Superquadric::quadric`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadric {
    /// The symmetric matrix `Q` [1/m²], rows first.
    pub q: Mat3<f64>,
    /// The linear term `B` [1/m].
    pub b: Vec3<f64>,
    /// The constant `C` (dimensionless).
    pub c: f64,
}

impl Quadric {
    /// `S(X) = XᵀQX + BᵀX + C` at `X` (in the frame the quadric is expressed in).
    #[inline]
    pub fn value<T: Scalar>(&self, x: &Vec3<T>) -> T {
        let mut s = c::<T>(self.c);
        for i in 0..3 {
            let mut qx = T::zero();
            for j in 0..3 {
                qx += x[j] * self.q[i][j];
            }
            s += x[i] * (qx + self.b[i]);
        }
        s
    }

    /// The quadric expressed in the base frame, for an obstacle frame placed at `rotation` (rows; maps
    /// obstacle-frame coordinates to base coordinates) and `translation` \[m\]: with
    /// `X_local = Rᵀ(X − t)`, `Q' = R Q Rᵀ`, `B' = R B − 2 Q' t`, `C' = tᵀ Q' t − (R B)ᵀ t + C`.
    pub fn transformed(&self, rotation: &Mat3<f64>, translation: &Vec3<f64>) -> Quadric {
        let r = rotation;
        let t = translation;
        // R Q Rᵀ
        let mut q = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut s = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        s += r[i][k] * self.q[k][l] * r[j][l];
                    }
                }
                q[i][j] = s;
            }
        }
        let rb: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| r[i][k] * self.b[k]).sum());
        let qt: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| q[i][k] * t[k]).sum());
        let b = std::array::from_fn(|i| rb[i] - 2.0 * qt[i]);
        let c = (0..3).map(|i| t[i] * qt[i] - rb[i] * t[i]).sum::<f64>() + self.c;
        Quadric { q, b, c }
    }

    /// The closest point (in pseudo-distance) of the segment `[M₁M₂]` (eqs. 41–44): returns
    /// `(λ_m, V(λ_m))` with `V(λ) = S(M₁ + λU)`, `U = M₂ − M₁`,
    /// `λ_m = −½ Uᵀ∇₁ / (UᵀQU)`, `∇₁ = 2Q·M₁ + B`, clamped to `[0, 1]` (the point is then `M₁` or `M₂`).
    ///
    /// `M₁, M₂` are in the frame the quadric is expressed in (the base frame after
    /// [`Quadric::transformed`]). Generic over [`Scalar`]: an interior `λ_m` carries the derivatives of
    /// the minimiser, so `V(λ_m)` is twice differentiable wherever the minimiser is interior.
    ///
    /// Degenerate case `UᵀQU ≈ 0` (a zero-length link, or a link along the axis of a planar quadric,
    /// relative to `‖Q‖·‖U‖²` below 1e-12): `V` is then affine in `λ`, and the lower end is taken
    /// (`λ = 0` when `Uᵀ∇₁ ≥ 0`, else `λ = 1`), so a zero-length link gives `λ = 0`.
    pub fn closest_on_segment<T: Scalar>(&self, m1: &Vec3<T>, m2: &Vec3<T>) -> (T, T) {
        let u = [m2[0] - m1[0], m2[1] - m1[1], m2[2] - m1[2]];
        let mut qu = [T::zero(); 3];
        let mut grad1 = [T::zero(); 3];
        for i in 0..3 {
            for j in 0..3 {
                qu[i] += u[j] * self.q[i][j];
                grad1[i] += m1[j] * self.q[i][j];
            }
            grad1[i] = grad1[i] * 2.0 + self.b[i];
        }
        let uqu = u[0] * qu[0] + u[1] * qu[1] + u[2] * qu[2];
        let ug = u[0] * grad1[0] + u[1] * grad1[1] + u[2] * grad1[2];
        let qnorm = self.q.iter().flatten().fold(0.0f64, |acc, v| acc.max(v.abs()));
        let uu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).re();
        let lambda = if uqu.re() > 1e-12 * qnorm * uu && uqu.re() > 0.0 {
            let l = -(ug / uqu) * 0.5;
            if l.re() <= 0.0 {
                T::zero()
            } else if l.re() >= 1.0 {
                T::one()
            } else {
                l
            }
        } else if ug.re() >= 0.0 {
            T::zero()
        } else {
            T::one()
        };
        let x = [m1[0] + lambda * u[0], m1[1] + lambda * u[1], m1[2] + lambda * u[2]];
        (lambda, self.value(&x))
    }
}

// ---------------------------------------------------------------------------------------------------
// Gauge function and scaling (used by the certified enclosing fit, `super::enclosing`).
// ---------------------------------------------------------------------------------------------------

impl Superquadric {
    /// The shape with every length (semi-axes, radii, half-heights, taper offsets) multiplied by
    /// `k > 0`, slopes and exponents unchanged: `S_k(X) = S(X / k)`, the solid scaled about the
    /// obstacle-frame origin. The result is validated.
    pub fn scaled(&self, k: f64) -> Result<Superquadric> {
        if !(k.is_finite() && k > 0.0) {
            return Err(Error::parameter("scale", k, "a finite scale > 0"));
        }
        let out = match *self {
            Superquadric::Ellipsoid { a, b, c } => Superquadric::Ellipsoid { a: k * a, b: k * b, c: k * c },
            Superquadric::Sphere { r } => Superquadric::Sphere { r: k * r },
            Superquadric::Even { a, b, c, n } => Superquadric::Even { a: k * a, b: k * b, c: k * c, n },
            Superquadric::Cylindrical { r, h, n } => Superquadric::Cylindrical { r: k * r, h: k * h, n },
            Superquadric::General { a, b, c, l, m, n } => {
                Superquadric::General { a: k * a, b: k * b, c: k * c, l, m, n }
            }
            Superquadric::Trapezoid { a, m, d, c, n } => {
                Superquadric::Trapezoid { a: k * a, m, d: k * d, c: k * c, n }
            }
            Superquadric::Pyramid { m1, d1, m2, d2, c, n } => {
                Superquadric::Pyramid { m1, d1: k * d1, m2, d2: k * d2, c: k * c, n }
            }
            Superquadric::Cone { m, d, c, n } => Superquadric::Cone { m, d: k * d, c: k * c, n },
            Superquadric::Ellipse { a, b } => Superquadric::Ellipse { a: k * a, b: k * b },
            Superquadric::Circle { r } => Superquadric::Circle { r: k * r },
            Superquadric::SuperEllipse { a, b, n } => Superquadric::SuperEllipse { a: k * a, b: k * b, n },
            Superquadric::Trapezoid2d { a, m, d, n } => {
                Superquadric::Trapezoid2d { a: k * a, m, d: k * d, n }
            }
        };
        out.validate()?;
        Ok(out)
    }

    /// A lower bound `ρ` \[m\] on the inradius about the origin: the ball (disc for planar forms) of
    /// radius `ρ` lies in the solid `S ≤ 0`. Every form contains the ellipsoid with its smallest
    /// half-widths (a power `2n ≥ 2` of a number in `[−1, 1]` is at most its square), so `ρ` is the
    /// smallest semi-axis, radius, half-height or tapered half-width (`d − |m|·extent`).
    pub fn inradius_bound(&self) -> f64 {
        match *self {
            Superquadric::Ellipsoid { a, b, c } | Superquadric::Even { a, b, c, .. } => a.min(b).min(c),
            Superquadric::General { a, b, c, .. } => a.min(b).min(c),
            Superquadric::Sphere { r } | Superquadric::Circle { r } => r,
            Superquadric::Cylindrical { r, h, .. } => r.min(h),
            Superquadric::Trapezoid { a, m, d, c, .. } => a.min(d - m.abs() * a).min(c),
            Superquadric::Pyramid { m1, d1, m2, d2, c, .. } => {
                (d1 - m1.abs() * c).min(d2 - m2.abs() * c).min(c)
            }
            Superquadric::Cone { m, d, c, .. } => (d - m.abs() * c).min(c),
            Superquadric::Ellipse { a, b } | Superquadric::SuperEllipse { a, b, .. } => a.min(b),
            Superquadric::Trapezoid2d { a, m, d, .. } => a.min(d - m.abs() * a),
        }
    }

    /// The gauge (Minkowski functional) of the solid at `x` (obstacle frame \[m\]):
    /// `γ(x) = min { t > 0 : S(x / t) ≤ 0 }`, so `S(x) ≤ 0 ⇔ γ(x) ≤ 1`, and `γ` is positively
    /// homogeneous. For a convex solid containing the ball of radius `ρ` ([`Self::inradius_bound`]), `γ`
    /// is convex and `1/ρ`-Lipschitz. Closed form `(Σ |xᵢ/aᵢ|^{2n})^{1/2n}` for the single-exponent
    /// untapered forms; otherwise bisection (64 steps) on `t ∈ (0, |x|/ρ]`, returning the upper end
    /// (a value `t` with `S(x/t) ≤ 0` as evaluated). Planar forms ignore `x[2]`. Dimensionless.
    pub fn gauge(&self, x: &[f64; 3]) -> f64 {
        let pw = |u: f64, p: i32| u.abs().powi(p);
        match *self {
            Superquadric::Ellipsoid { a, b, c } => {
                ((x[0] / a).powi(2) + (x[1] / b).powi(2) + (x[2] / c).powi(2)).sqrt()
            }
            Superquadric::Sphere { r } => (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt() / r,
            Superquadric::Even { a, b, c, n } => {
                let p = even(n);
                let m = (x[0] / a).abs().max((x[1] / b).abs()).max((x[2] / c).abs());
                if m == 0.0 {
                    return 0.0;
                }
                m * (pw(x[0] / a / m, p) + pw(x[1] / b / m, p) + pw(x[2] / c / m, p)).powf(1.0 / p as f64)
            }
            Superquadric::Ellipse { a, b } => ((x[0] / a).powi(2) + (x[1] / b).powi(2)).sqrt(),
            Superquadric::Circle { r } => (x[0] * x[0] + x[1] * x[1]).sqrt() / r,
            Superquadric::SuperEllipse { a, b, n } => {
                let p = even(n);
                let m = (x[0] / a).abs().max((x[1] / b).abs());
                if m == 0.0 {
                    return 0.0;
                }
                m * (pw(x[0] / a / m, p) + pw(x[1] / b / m, p)).powf(1.0 / p as f64)
            }
            _ => {
                let norm = if self.is_planar() {
                    (x[0] * x[0] + x[1] * x[1]).sqrt()
                } else {
                    (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
                };
                if norm == 0.0 {
                    return 0.0;
                }
                // Safeguarded Newton on φ(t) = S(x/t) (φ' by a dual number), inside the bracket
                // (lo, hi] with φ(hi) ≤ 0; the result is a t with φ(t) ≤ 0 as evaluated.
                let phi = |t: f64| -> (f64, f64) {
                    let tt = crate::scalar::Dual64::new(t, 1.0);
                    let y = x.map(|v| crate::scalar::Dual64::from(v) / tt);
                    let s = self.surface(&y);
                    (s.re, s.eps)
                };
                let mut hi = norm / self.inradius_bound() * (1.0 + 1e-12);
                while self.value(&[x[0] / hi, x[1] / hi, x[2] / hi]) > 0.0 {
                    hi *= 1.0 + 1e-9; // only reached through rounding
                }
                let mut lo = 0.0f64;
                let mut t = hi;
                for _ in 0..100 {
                    let (f, df) = phi(t);
                    if f <= 0.0 {
                        hi = hi.min(t);
                    } else {
                        lo = lo.max(t);
                    }
                    if hi - lo <= 1e-15 * hi {
                        break;
                    }
                    let newton = t - f / df;
                    if newton.is_finite() && (newton - t).abs() <= 1e-14 * t {
                        // Converged: step just past the root to the inside.
                        let mut c = newton.max(t) * (1.0 + 1e-13);
                        for _ in 0..50 {
                            if c >= hi || self.value(&[x[0] / c, x[1] / c, x[2] / c]) <= 0.0 {
                                break;
                            }
                            c *= 1.0 + 1e-12;
                        }
                        hi = hi.min(c);
                        break;
                    }
                    t = if newton.is_finite() && newton > lo && newton < hi {
                        newton
                    } else {
                        0.5 * (lo + hi)
                    };
                }
                hi
            }
        }
    }
}
