//! Sampled Cartesian paths for the tip, in the base frame \[m\], timed in seconds.
//!
//! Sample `k` is at `t_k = k·dt`; sample 0 is the start (the initial configuration, not solved) and the
//! last sample is at the path's duration.
//!
//! Orientation targets (pose tasks): a path may prescribe the tip orientation over time
//! ([`Path::rotation`]): a [`Path::Line`] with start and end orientations, or [`Path::Poses`] with an
//! orientation on every knot. Orientations are interpolated along the geodesic of SO(3) (slerp, the
//! shortest way): `R(s) = R₀ · exp(s · log(R₀ᵀ R₁))`, `s ∈ [0, 1]` the same fraction that moves the
//! position, so the angular speed is `θ · ṡ(t)` with `θ = ‖log(R₀ᵀ R₁)‖ ∈ [0, π]` the angle between the
//! ends. Paths without an orientation leave it to the caller (the tracker's constant `rotation`, or the
//! initial tip orientation). Rotations are row-major [`Mat3`]: columns are the desired tip axes in the
//! base frame.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use crate::error::{Error, Result};
use crate::scalar::{Mat3, Vec3};

/// A tip path: a closed set of shapes.
#[derive(Debug, Clone, PartialEq)]
pub enum Path {
    /// Straight line from `from` to `to` in `duration` \[s\] with a trapezoidal velocity profile:
    /// constant acceleration for `accel` × duration, cruise, constant deceleration for `decel` ×
    /// duration (`accel + decel ≤ 1`).
    Line {
        /// Start point \[m\].
        from: Vec3<f64>,
        /// End point \[m\].
        to: Vec3<f64>,
        /// Duration \[s\].
        duration: f64,
        /// Fraction of the duration spent accelerating.
        accel: f64,
        /// Fraction of the duration spent decelerating.
        decel: f64,
        /// Start and end tip orientations `[R_from, R_to]`, slerped with the position's fraction
        /// `s(t)` ([`slerp`]); `None`: the path prescribes no orientation.
        orientation: Option<[Mat3<f64>; 2]>,
    },
    /// Circle at constant speed: `c + r (cos θ u + sin θ v)`, `θ = θ₀ + (speed / r) t`, counter-clockwise
    /// about `u × v`, for `laps` laps.
    Circle {
        /// Centre \[m\].
        center: Vec3<f64>,
        /// Radius \[m\].
        radius: f64,
        /// Tangential speed \[m/s\].
        speed: f64,
        /// Number of laps.
        laps: f64,
        /// Start angle θ₀ \[rad\].
        start_angle: f64,
        /// First in-plane unit axis.
        u: Vec3<f64>,
        /// Second in-plane unit axis, orthogonal to `u`.
        v: Vec3<f64>,
    },
    /// A fixed point held for `duration` \[s\].
    Fixed {
        /// The point \[m\].
        point: Vec3<f64>,
        /// Duration \[s\].
        duration: f64,
    },
    /// User samples: `points[k − 1]` is the target of sample `k ≥ 1`.
    Samples {
        /// The points \[m\].
        points: Vec<Vec3<f64>>,
    },
    /// Timed knots: the tip is at `points[i]` (with orientation `rotations[i]`) at `times[i]` \[s\].
    /// Between knots `i` and `i + 1` the fraction is `s = (t − tᵢ)/(tᵢ₊₁ − tᵢ)`, shaped by
    /// `profile` ([`Profile::shape`]); the position is `pᵢ + s (pᵢ₊₁ − pᵢ)` and the orientation
    /// `slerp(Rᵢ, Rᵢ₊₁, s)`. The last knot is held after its time; the duration is the last time.
    /// Needs at least two knots, `times[0] = 0` and strictly increasing times.
    Poses {
        /// Knot times \[s\]: `times[0] = 0`, strictly increasing.
        times: Vec<f64>,
        /// Knot positions \[m\], one per time.
        points: Vec<Vec3<f64>>,
        /// Knot orientations, one per time (`None`: the path prescribes no orientation).
        rotations: Option<Vec<Mat3<f64>>>,
        /// How the fraction runs between knots.
        profile: Profile,
    },
}

/// How the fraction `s ∈ [0, 1]` runs along a segment between two knots of a [`Path::Poses`], as
/// a function of the segment's time fraction `u = (t − tᵢ)/(tᵢ₊₁ − tᵢ)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// `s = u`: constant velocity per segment (velocity jumps at the knots).
    #[default]
    Linear,
    /// `s = 3u² − 2u³` (C¹ smoothstep): velocity `ds/du = 6u(1 − u)` is zero at both ends, so the tip
    /// stops at every knot; peak `ds/du = 3/2` mid-segment.
    Smooth,
}

impl Profile {
    /// The fraction `s(u)` for the time fraction `u`, clamped to `[0, 1]`.
    pub fn shape(self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            Profile::Linear => u,
            Profile::Smooth => u * u * (3.0 - 2.0 * u),
        }
    }

    /// The largest slope `ds/du` (1 for linear, 3/2 for smooth).
    pub fn max_slope(self) -> f64 {
        match self {
            Profile::Linear => 1.0,
            Profile::Smooth => 1.5,
        }
    }
}

fn finite3(name: &str, v: &Vec3<f64>) -> Result<()> {
    crate::error::check_finite(name, v)
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v > 0.0 && v.is_finite() { Ok(()) } else { Err(Error::parameter(name, v, "a finite value > 0")) }
}

impl Path {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            Path::Line { from, to, duration, accel, decel, orientation } => {
                finite3("path.from", from)?;
                finite3("path.to", to)?;
                positive("path.duration", *duration)?;
                if !(*accel > 0.0 && *decel > 0.0 && accel + decel <= 1.0) {
                    return Err(Error::parameter(
                        "path.accel + path.decel",
                        format!("{accel} + {decel}"),
                        "accel > 0, decel > 0, accel + decel <= 1",
                    ));
                }
                if let Some([r0, r1]) = orientation {
                    check_rotation("path.from_rpy", r0)?;
                    check_rotation("path.to_rpy", r1)?;
                }
                Ok(())
            }
            Path::Circle { center, radius, speed, laps, start_angle, u, v } => {
                finite3("path.center", center)?;
                positive("path.radius", *radius)?;
                positive("path.speed", *speed)?;
                positive("path.laps", *laps)?;
                crate::error::check_finite("path.start_angle", &[*start_angle])?;
                let d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
                let nu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if (nu - 1.0).abs() > 1e-9 || (nv - 1.0).abs() > 1e-9 || d.abs() > 1e-9 {
                    return Err(Error::parameter(
                        "path.u, path.v",
                        format!("{u:?}, {v:?}"),
                        "orthonormal axes",
                    ));
                }
                Ok(())
            }
            Path::Fixed { point, duration } => {
                finite3("path.point", point)?;
                positive("path.duration", *duration)
            }
            Path::Samples { points } => {
                if points.is_empty() {
                    return Err(Error::parameter("path.points", "[]", "at least one point"));
                }
                for p in points {
                    finite3("path.points", p)?;
                }
                Ok(())
            }
            Path::Poses { times, points, rotations, .. } => {
                if times.len() < 2 {
                    return Err(Error::parameter(
                        "path.points",
                        format!("{} knot(s)", times.len()),
                        "at least two knots, the first at t = 0",
                    ));
                }
                if points.len() != times.len() {
                    return Err(Error::Dimension {
                        what: "path.points (one position per knot time)",
                        expected: times.len(),
                        got: points.len(),
                    });
                }
                if let Some(r) = rotations {
                    if r.len() != times.len() {
                        return Err(Error::Dimension {
                            what: "path.points[].rpy (one orientation per knot time)",
                            expected: times.len(),
                            got: r.len(),
                        });
                    }
                }
                for (i, t) in times.iter().enumerate() {
                    if !t.is_finite() {
                        return Err(Error::parameter(format!("path.points[{i}].t"), t, "a finite time [s]"));
                    }
                }
                if times[0] != 0.0 {
                    return Err(Error::parameter(
                        "path.points[0].t",
                        times[0],
                        "0: the first knot is the start",
                    ));
                }
                if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
                    return Err(Error::parameter(
                        format!("path.points[{}].t", i + 1),
                        times[i + 1],
                        format!("times strictly increasing: a time [s] > points[{i}].t = {}", times[i]),
                    ));
                }
                for (i, p) in points.iter().enumerate() {
                    finite3(&format!("path.points[{i}].xyz"), p)?;
                }
                for (i, r) in rotations.iter().flatten().enumerate() {
                    check_rotation(&format!("path.points[{i}].rpy"), r)?;
                }
                Ok(())
            }
        }
    }

    /// Whether the path prescribes the tip orientation ([`Path::rotation`] is `Some`).
    pub fn prescribes_orientation(&self) -> bool {
        matches!(self, Path::Line { orientation: Some(_), .. } | Path::Poses { rotations: Some(_), .. })
    }

    /// Number of solved samples `K` at period `dt` (samples `1 ..= K`).
    pub fn samples(&self, dt: f64) -> usize {
        match self {
            Path::Samples { points } => points.len(),
            Path::Circle { laps, .. } => (self.lap_samples(dt).unwrap_or(0) as f64 * laps).round() as usize,
            _ => (self.duration(dt) / dt).round() as usize,
        }
    }

    /// Samples per lap for circles.
    pub fn lap_samples(&self, dt: f64) -> Option<usize> {
        match self {
            Path::Circle { radius, speed, .. } => {
                Some((2.0 * std::f64::consts::PI * radius / speed / dt).round() as usize)
            }
            _ => None,
        }
    }

    /// Duration \[s\].
    pub fn duration(&self, dt: f64) -> f64 {
        match self {
            Path::Line { duration, .. } | Path::Fixed { duration, .. } => *duration,
            Path::Circle { radius, speed, laps, .. } => laps * 2.0 * std::f64::consts::PI * radius / speed,
            Path::Samples { points } => points.len() as f64 * dt,
            Path::Poses { times, .. } => times.last().copied().unwrap_or(0.0),
        }
    }

    /// The target position of sample `k` at `t = k·dt`.
    pub fn position(&self, k: usize, dt: f64) -> Vec3<f64> {
        let t = k as f64 * dt;
        match self {
            Path::Line { from, to, duration, accel, decel, .. } => {
                let s = trapezoid(t, *duration, *accel, *decel);
                [
                    from[0] + s * (to[0] - from[0]),
                    from[1] + s * (to[1] - from[1]),
                    from[2] + s * (to[2] - from[2]),
                ]
            }
            Path::Circle { center, radius, speed, start_angle, u, v, .. } => {
                let th = start_angle + speed / radius * t;
                let (s, c) = th.sin_cos();
                [
                    center[0] + radius * (c * u[0] + s * v[0]),
                    center[1] + radius * (c * u[1] + s * v[1]),
                    center[2] + radius * (c * u[2] + s * v[2]),
                ]
            }
            Path::Fixed { point, .. } => *point,
            Path::Samples { points } => points[k.clamp(1, points.len()) - 1],
            Path::Poses { times, points, profile, .. } => {
                let (i, s) = knot_segment(times, *profile, t);
                match points.get(i + 1) {
                    Some(b) if s > 0.0 => {
                        let a = &points[i];
                        [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
                    }
                    _ => points[i],
                }
            }
        }
    }

    /// The target orientation of sample `k` at `t = k·dt`, or `None` when the path prescribes none (then
    /// the caller's constant orientation applies). Geodesic interpolation ([`slerp`]) with the same
    /// fraction as [`Path::position`]; exact at the ends and at the knots.
    pub fn rotation(&self, k: usize, dt: f64) -> Option<Mat3<f64>> {
        let t = k as f64 * dt;
        match self {
            Path::Line { duration, accel, decel, orientation: Some([r0, r1]), .. } => {
                Some(slerp(r0, r1, trapezoid(t, *duration, *accel, *decel)))
            }
            Path::Poses { times, rotations: Some(r), profile, .. } => {
                let (i, s) = knot_segment(times, *profile, t);
                Some(match r.get(i + 1) {
                    Some(b) => slerp(&r[i], b, s),
                    None => r[i],
                })
            }
            _ => None,
        }
    }
}

/// The segment `i` of knot times `times` that contains `t` (`tᵢ ≤ t < tᵢ₊₁`; the last knot from its
/// time on, the first before it) and the shaped fraction `s ∈ [0, 1)` along it.
fn knot_segment(times: &[f64], profile: Profile, t: f64) -> (usize, f64) {
    let n = times.len();
    if n == 0 || t <= times[0] {
        return (0, 0.0);
    }
    if t >= times[n - 1] {
        return (n - 1, 0.0);
    }
    // first index with times[j] > t; 1 ≤ j ≤ n − 1 here
    let j = times.partition_point(|&ti| ti <= t);
    let (ta, tb) = (times[j - 1], times[j]);
    (j - 1, profile.shape((t - ta) / (tb - ta)))
}

fn check_rotation(name: &str, r: &Mat3<f64>) -> Result<()> {
    crate::error::check_finite(name, r.as_flattened())?;
    // RᵀR = I and det R = +1, to rounding of rotations built from angles.
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let d = r[0][i] * r[0][j] + r[1][i] * r[1][j] + r[2][i] * r[2][j];
            worst = worst.max((d - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if worst > 1e-9 || det <= 0.0 {
        return Err(Error::parameter(name, format!("{r:?}"), "a rotation matrix (RᵀR = I, det R = +1)"));
    }
    Ok(())
}

fn quaternion(r: &Mat3<f64>) -> UnitQuaternion<f64> {
    let m = Matrix3::new(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

/// Geodesic interpolation between two rotations: `R(s) = R₀ · exp(s · log(R₀ᵀ R₁))` for
/// `s ∈ [0, 1]` (quaternion slerp), returning `R₀` for `s ≤ 0` and `R₁` for `s ≥ 1` exactly. The
/// relative rotation is taken the short way (angle `θ ∈ [0, π]`), so `angle(R(s), R₀) = s θ`; at
/// exactly `θ = π` both ways are equally short and the one about the axis of `R₀ᵀ R₁`'s quaternion
/// (scalar part made ≥ 0) is taken.
pub fn slerp(from: &Mat3<f64>, to: &Mat3<f64>, s: f64) -> Mat3<f64> {
    if s <= 0.0 {
        return *from;
    }
    if s >= 1.0 {
        return *to;
    }
    let q0 = quaternion(from);
    let step = q0.inverse() * quaternion(to);
    let q = q0 * UnitQuaternion::from_scaled_axis(step.scaled_axis() * s);
    let m = q.to_rotation_matrix();
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// Normalised arc length `s(t) ∈ [0, 1]` of a trapezoidal velocity profile of duration `T` with
/// acceleration and deceleration phases `a·T` and `d·T`: peak speed `1 / (T (1 − (a + d)/2))`.
pub fn trapezoid(t: f64, duration: f64, accel: f64, decel: f64) -> f64 {
    let (ta, td) = (accel * duration, decel * duration);
    let vmax = 1.0 / (duration - 0.5 * (ta + td));
    if t <= 0.0 {
        0.0
    } else if t < ta {
        0.5 * vmax / ta * t * t
    } else if t <= duration - td {
        0.5 * vmax * ta + vmax * (t - ta)
    } else if t < duration {
        let r = duration - t;
        1.0 - 0.5 * vmax / td * r * r
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_is_continuous_and_reaches_one() {
        let (t, a, d) = (3.0, 0.25, 0.25);
        assert_eq!(trapezoid(0.0, t, a, d), 0.0);
        approx::assert_abs_diff_eq!(trapezoid(3.0, t, a, d), 1.0, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(trapezoid(1.5, t, a, d), 0.5, epsilon = 1e-15);
        for &x in &[0.75, 2.25] {
            approx::assert_abs_diff_eq!(
                trapezoid(x - 1e-9, t, a, d),
                trapezoid(x + 1e-9, t, a, d),
                epsilon = 1e-8
            );
        }
    }

    #[test]
    fn reference_circle_has_2500_samples_per_lap() {
        let c = Path::Circle {
            center: [0.7, 0.45, 0.0],
            radius: 1.0 / std::f64::consts::PI,
            speed: 0.8,
            laps: 6.0,
            start_angle: std::f64::consts::FRAC_PI_2,
            u: [1.0, 0.0, 0.0],
            v: [0.0, 1.0, 0.0],
        };
        assert_eq!(c.lap_samples(1e-3), Some(2500));
        assert_eq!(c.samples(1e-3), 15000);
        let p = c.position(2500, 1e-3);
        approx::assert_abs_diff_eq!(p[1], 0.45 + 1.0 / std::f64::consts::PI, epsilon = 1e-12);
    }
}
