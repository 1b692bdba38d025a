//! Task spaces: what the end-effector must track, and the task residual `ε_x = x_d ⊖ f(q)`.
//!
//! * [`Task::Planar`]: the tip position `(x, y)` in the base frame [m] (m = 2).
//! * [`Task::Position`]: the tip position `(x, y, z)` [m] (m = 3).
//! * [`Task::Pose`]: position and orientation (m = 6). The orientation error is the rotation vector
//!   `e_R = log(R_d · R(q)ᵀ)` [rad], expressed in the base frame: the axis times the angle of the rotation
//!   that carries the current tip orientation onto the desired one. `e_R = 0` exactly when the
//!   orientations agree; its norm is the angle between them (valid below π, where the logarithm is
//!   smooth; near π the direction of `e_R` is ill-defined and the residual is clamped finite).
//!
//! The residual is written once over the generic scalar; its Jacobian `∂ε_x/∂q` spans the same row
//! space as the tip's geometric Jacobian (rows of position and, for poses, orientation), so its kernel
//! is the self-motion space used by the null-space projection.

use crate::kinematics::Frame;
use crate::scalar::{IDENTITY, Mat3, Scalar, Vec3, c};

/// The task space: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Task {
    /// Tip position `(x, y)` in the base plane [m].
    Planar,
    /// Tip position `(x, y, z)` [m].
    Position,
    /// Tip position [m] and orientation [rad].
    Pose,
}

/// A desired tip pose in the base frame. Planar tasks read `position[0..2]`, position tasks
/// `position`, pose tasks both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Desired tip position [m].
    pub position: Vec3<f64>,
    /// Desired tip orientation (rows; columns are the desired tip axes in the base frame).
    pub rotation: Mat3<f64>,
}

impl Target {
    /// A position target with the identity orientation.
    pub fn at(position: Vec3<f64>) -> Self {
        Target { position, rotation: IDENTITY }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().chain(self.rotation.iter().flatten()).all(|v| v.is_finite())
    }
}

/// Tracking error of one solution: position [m] and orientation [rad] parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskError {
    /// Euclidean norm of the position error [m].
    pub position: f64,
    /// Angle between desired and reached orientation [rad] (0 for position tasks).
    pub orientation: f64,
}

impl Task {
    /// The task dimension `m`.
    pub fn dim(self) -> usize {
        match self {
            Task::Planar => 2,
            Task::Position => 3,
            Task::Pose => 6,
        }
    }

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Task::Planar => "planar",
            Task::Position => "position",
            Task::Pose => "pose",
        }
    }

    /// Writes the residual `ε_x = x_d ⊖ f(q)` (length [`Task::dim`]) of the tip frame `tip`.
    #[inline]
    pub fn residual<T: Scalar>(self, target: &Target, tip: &Frame<T>, out: &mut [T]) {
        let m = self.dim().min(3);
        for a in 0..m {
            out[a] = c::<T>(target.position[a]) - tip.p[a];
        }
        if self == Task::Pose {
            let e = orientation_error(&target.rotation, &tip.r);
            out[3..6].copy_from_slice(&e);
        }
    }

    /// The tracking error of a tip frame with respect to `target`.
    pub fn error(self, target: &Target, tip: &Frame<f64>) -> TaskError {
        let mut r = [0.0; 6];
        self.residual(target, tip, &mut r);
        let m = self.dim().min(3);
        let position = r[..m].iter().map(|v| v * v).sum::<f64>().sqrt();
        let orientation =
            if self == Task::Pose { r[3..6].iter().map(|v| v * v).sum::<f64>().sqrt() } else { 0.0 };
        TaskError { position, orientation }
    }
}

/// The rotation vector `log(R_d · Rᵀ)` [rad] in the base frame, written with plain arithmetic so
/// that nested duals differentiate it.
///
/// With `M = R_d Rᵀ`, `v = ½ vee(M − Mᵀ) = sin θ · u` and `cos θ = (tr M − 1)/2`, the result is
/// `θ / sin θ · v`, where `θ / sin θ = atan2(|v|, cos θ) / |v|`, replaced near `θ = 0` by the series
/// `1 + s²/6 + 3 s⁴/40` in `s² = |v|²` (truncation error below 1e-25 for `s² < 1e-8`) so that the value
/// and its derivatives stay exact and finite at the solution.
pub fn orientation_error<T: Scalar>(desired: &Mat3<f64>, r: &Mat3<T>) -> Vec3<T> {
    // M = R_d Rᵀ : M_ij = Σ_l Rd_il R_jl
    let mut m = [[T::zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = r[j][0] * desired[i][0] + r[j][1] * desired[i][1] + r[j][2] * desired[i][2];
        }
    }
    let v = [(m[2][1] - m[1][2]) * 0.5, (m[0][2] - m[2][0]) * 0.5, (m[1][0] - m[0][1]) * 0.5];
    let cos = (m[0][0] + m[1][1] + m[2][2] - c::<T>(1.0)) * 0.5;
    let s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let factor = if s2.re() < 1e-8 && cos.re() > 0.0 {
        c::<T>(1.0) + s2 * (1.0 / 6.0) + s2 * s2 * (3.0 / 40.0)
    } else {
        // Near θ = π the rotation vector's direction is ill-defined; keep it finite.
        let s = if s2.re() < 1e-24 { c::<T>(1e-12) } else { s2.sqrt() };
        s.atan2(cos) / s
    };
    [v[0] * factor, v[1] * factor, v[2] * factor]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::axis_angle;

    #[test]
    fn orientation_error_is_the_rotation_vector() {
        let axis = [0.267_261_241_912_424_4, 0.534_522_483_824_848_8, 0.801_783_725_737_273_2];
        for &angle in &[0.0, 1e-9, 1e-5, 0.3, 1.5, 3.0] {
            let rd = axis_angle(&axis, angle);
            let e = orientation_error(&rd, &IDENTITY);
            for a in 0..3 {
                approx::assert_abs_diff_eq!(e[a], axis[a] * angle, epsilon = 1e-14);
            }
        }
    }
}
