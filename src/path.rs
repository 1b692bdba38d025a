//! Sampled Cartesian paths for the tip, in the base frame [m], timed in seconds.
//!
//! Sample `k` is at `t_k = k·dt`; sample 0 is the start (the initial configuration, not solved) and the
//! last sample is at the path's duration. Orientation targets (pose tasks) are constant along a path:
//! the path's `rotation`, or the initial tip orientation when none is given.

use crate::error::{Error, Result};
use crate::scalar::Vec3;

/// A tip path: a closed set of shapes.
#[derive(Debug, Clone, PartialEq)]
pub enum Path {
    /// Straight line from `from` to `to` in `duration` [s] with a trapezoidal velocity profile:
    /// constant acceleration for `accel` × duration, cruise, constant deceleration for `decel` ×
    /// duration (`accel + decel ≤ 1`).
    Line {
        /// Start point [m].
        from: Vec3<f64>,
        /// End point [m].
        to: Vec3<f64>,
        /// Duration [s].
        duration: f64,
        /// Fraction of the duration spent accelerating.
        accel: f64,
        /// Fraction of the duration spent decelerating.
        decel: f64,
    },
    /// Circle at constant speed: `c + r (cos θ u + sin θ v)`, `θ = θ₀ + (speed / r) t`, counter-clockwise
    /// about `u × v`, for `laps` laps.
    Circle {
        /// Centre [m].
        center: Vec3<f64>,
        /// Radius [m].
        radius: f64,
        /// Tangential speed [m/s].
        speed: f64,
        /// Number of laps.
        laps: f64,
        /// Start angle θ₀ [rad].
        start_angle: f64,
        /// First in-plane unit axis.
        u: Vec3<f64>,
        /// Second in-plane unit axis, orthogonal to `u`.
        v: Vec3<f64>,
    },
    /// A fixed point held for `duration` [s].
    Fixed {
        /// The point [m].
        point: Vec3<f64>,
        /// Duration [s].
        duration: f64,
    },
    /// User samples: `points[k − 1]` is the target of sample `k ≥ 1`.
    Samples {
        /// The points [m].
        points: Vec<Vec3<f64>>,
    },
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
            Path::Line { from, to, duration, accel, decel } => {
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
        }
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

    /// Duration [s].
    pub fn duration(&self, dt: f64) -> f64 {
        match self {
            Path::Line { duration, .. } | Path::Fixed { duration, .. } => *duration,
            Path::Circle { radius, speed, laps, .. } => laps * 2.0 * std::f64::consts::PI * radius / speed,
            Path::Samples { points } => points.len() as f64 * dt,
        }
    }

    /// The target position of sample `k` at `t = k·dt`.
    pub fn position(&self, k: usize, dt: f64) -> Vec3<f64> {
        let t = k as f64 * dt;
        match self {
            Path::Line { from, to, duration, accel, decel } => {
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
        }
    }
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
