//! Task spaces: what the end-effector must track, and the task residual `ε_x = x_d ⊖ f(q)`.
//!
//! * [`Task::Planar`]: the tip position `(x, y)` in the base frame \[m\] (m = 2).
//! * [`Task::Position`]: the tip position `(x, y, z)` \[m\] (m = 3).
//! * [`Task::Pose`]: position and orientation (m = 6). The orientation error is the rotation vector
//!   `e_R = log(R_d · R(q)ᵀ)` \[rad\], expressed in the base frame: the axis times the angle of the rotation
//!   that carries the current tip orientation onto the desired one. `e_R = 0` exactly when the
//!   orientations agree; its norm is the angle between them, in `[0, π]`.
//!
//! # The orientation error at every angle
//!
//! [`orientation_error`] is the principal logarithm: with `M = R_d Rᵀ = exp([θu]×)`, the skew part
//! `v = ½ vee(M − Mᵀ) = sin θ · u` and `cos θ = (tr M − 1)/2`, it returns `θu` with `θ ∈ (−π, π]`.
//!
//! * Below π/2 (`cos θ > 0`): `e_R = θ / sin θ · v` (with the series near 0); `v` carries the axis
//!   with full relative accuracy there (its rounding error is amplified by `θ / sin θ ≤ π/2`).
//! * From π/2 on (`cos θ ≤ 0`), where `v` vanishes towards π: the axis comes from the symmetric part,
//!   `B = (½(M + Mᵀ) − cos θ · I) / (1 − cos θ) = u uᵀ`: at the index `i` of the largest diagonal entry
//!   `u_i = √B_ii` (`tr B = 1` for any matrix, so `B_ii ≥ 1/3`; and `1 − cos θ ≥ 1`, so `B` is as
//!   accurate as `M`: nothing needs clamping), `u_j = B_ij / u_i`, and the signed angle
//!   `θ = atan2(u·v, cos θ)`, accurate up to π because `u·v` keeps its absolute accuracy.
//!
//! The two `atan2` are evaluated in a form whose dual derivatives stay finite when `cos θ = 0` exactly
//! (num-dual differentiates `atan2(y, x)` as `atan(y / x)`).
//!
//! Each branch is an exact formula for the logarithm on SO(3) in its region, so value, first and
//! second derivatives (on duals, along curves in SO(3) such as the kinematics' frames) agree where the
//! branches meet. The choice of `i` does not matter either: another index gives `−u`, which turns the
//! sign of `u·v` and so of `θ`, and `θu` is unchanged. The result is smooth everywhere except the
//! unavoidable flip between `πu` and `−πu` at the cut `θ = π`; exactly there it is finite (`+πu`, the
//! sign of `u` fixed by `u_i > 0`) and its derivatives are those of the smooth branch through that
//! value (`atan2` is smooth at `(0, −1)`), so Newton can start at a target turned by π.
//! [`continuous_rotation_vector`] picks, for reports, the representation of a rotation vector nearest
//! the previous one, so a recorded orientation does not jump at the cut.
//!
//! The residual is written once over the generic scalar; its Jacobian `∂ε_x/∂q` spans the same row
//! space as the tip's geometric Jacobian (rows of position and, for poses, orientation), so its kernel
//! is the self-motion space used by the null-space projection.

use crate::kinematics::forward::Frame;
use crate::scalar::{IDENTITY, Mat3, Scalar, Vec3, c, dot};

/// The task space: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Task {
    /// Tip position `(x, y)` in the base plane \[m\].
    Planar,
    /// Tip position `(x, y, z)` \[m\].
    Position,
    /// Tip position \[m\] and orientation \[rad\].
    Pose,
}

/// A desired tip pose in the base frame. Planar tasks read `position[0..2]`, position tasks
/// `position`, pose tasks both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Desired tip position \[m\].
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

    /// Whether the target can be tracked: finite, with a proper rotation (see [`proper_rotation`]).
    pub fn is_valid(&self) -> bool {
        self.is_finite() && proper_rotation(&self.rotation)
    }
}

/// Whether `r` is a proper rotation: orthonormal columns (to 1e-6) and `det r = +1` (a mirrored
/// frame, det −1, is not one).
pub fn proper_rotation(r: &Mat3<f64>) -> bool {
    let orthonormal = (0..3).all(|i| {
        (0..3).all(|j| {
            let d: f64 = (0..3).map(|l| r[l][i] * r[l][j]).sum();
            (d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-6
        })
    });
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    orthonormal && det > 0.0
}

/// Tracking error of one solution: position \[m\] and orientation \[rad\] parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskError {
    /// Euclidean norm of the position error \[m\].
    pub position: f64,
    /// Angle between desired and reached orientation \[rad\] (0 for position tasks).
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

/// The rotation vector `log(R_d · Rᵀ)` \[rad\] in the base frame: the principal one, `θu` with
/// `θ ∈ (−π, π]` (see the module documentation for the two branches), written with plain arithmetic so
/// that nested duals differentiate it.
///
/// With `M = R_d Rᵀ`, `v = ½ vee(M − Mᵀ) = sin θ · u` and `cos θ = (tr M − 1)/2`:
///
/// * `cos θ > 0`: `θ / sin θ · v`, where `θ / sin θ = atan2(|v|, cos θ) / |v|`, replaced near `θ = 0` by
///   the series `1 + s²/6 + 3 s⁴/40` in `s² = |v|²` (truncation error below 1e-25 for `s² < 1e-8`) so
///   that the value and its derivatives stay exact and finite at the solution;
/// * `cos θ ≤ 0`: `θu` with `u` from `B = (½(M + Mᵀ) − cos θ · I)/(1 − cos θ) = u uᵀ` (largest diagonal
///   entry `B_ii`, `u_i = √B_ii > 0`, `u_j = B_ij / u_i`) and `θ = atan2(u·v, cos θ)`.
///
/// Finite, with finite first and second derivatives, for every rotation matrix, slightly
/// non-orthonormal ones included (and for every finite matrix except where `u·v` and `cos θ` vanish
/// together, which no rotation reaches).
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
    if cos.re() > 0.0 {
        let s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        let factor = if s2.re() < 1e-8 {
            c::<T>(1.0) + s2 * (1.0 / 6.0) + s2 * s2 * (3.0 / 40.0)
        } else {
            let s = s2.sqrt();
            angle(s, cos) / s
        };
        return [v[0] * factor, v[1] * factor, v[2] * factor];
    }
    // B = (S − cos θ · I)/(1 − cos θ) = u uᵀ with S = ½(M + Mᵀ); 1 − cos θ ≥ 1 here.
    let inv = (c::<T>(1.0) - cos).recip();
    let b = |i: usize, j: usize| {
        let s = (m[i][j] + m[j][i]) * 0.5;
        if i == j { (s - cos) * inv } else { s * inv }
    };
    let diag = [b(0, 0), b(1, 1), b(2, 2)];
    let mut i = 0;
    for k in 1..3 {
        if diag[k].re() > diag[i].re() {
            i = k;
        }
    }
    // tr B = 1 identically, so B_ii ≥ 1/3 (up to rounding) and the square root is regular.
    let ui = diag[i].sqrt();
    let mut u = [T::zero(); 3];
    for j in 0..3 {
        u[j] = if j == i { ui } else { b(i, j) / ui };
    }
    // u·v = sin θ with the sign that matches u; at the cut (u·v = 0) atan2 gives ±π: keep +π.
    let mut theta = angle(dot(&u, &v), cos);
    if theta.re() <= -std::f64::consts::PI {
        theta += c::<T>(std::f64::consts::TAU);
    }
    [u[0] * theta, u[1] * theta, u[2] * theta]
}

/// `atan2(y, x)` whose derivatives stay finite on the whole circle: num-dual differentiates
/// `atan2(y, x)` as `atan(y / x)`, which divides by `x = 0` at a right angle, so when `|y| > |x|` this
/// uses `±π/2 − atan(x / y)` instead (the same function). `(x, y)` must not be `(0, 0)`.
#[inline]
fn angle<T: Scalar>(y: T, x: T) -> T {
    if x.re().abs() >= y.re().abs() {
        y.atan2(x)
    } else {
        let quarter = if y.re() > 0.0 { std::f64::consts::FRAC_PI_2 } else { -std::f64::consts::FRAC_PI_2 };
        c::<T>(quarter) - (x / y).atan()
    }
}

/// Among the rotation vectors that represent the same rotation as `e` (any rotation vector, e.g. an
/// [`orientation_error`] or the rotation vector of a tip orientation), the one nearest `previous`
/// \[rad\]: `(θ + 2πk) u` for `e = θu` (`|u| = 1`), with the integer `k` that minimises the distance,
/// `k = round((u·previous − θ) / 2π)` (the distance is a quadratic in `θ + 2πk`). `k = −1` gives the
/// antipodal representation `−(2π − θ) u`. For `e = 0` (the identity, whose representations are
/// `2πk w` for any unit `w`) the direction is `previous / |previous|`.
///
/// Applied sample by sample along a trajectory (`previous` = the last output), it keeps a recorded
/// orientation continuous across the cut at `±π`, where the principal rotation vector flips from
/// `πu` to `−πu`: the output then winds past π instead of jumping. Returns `e` unchanged when
/// `previous` is not finite, or when both are zero.
pub fn continuous_rotation_vector(previous: &Vec3<f64>, e: Vec3<f64>) -> Vec3<f64> {
    let norm = dot(&e, &e).sqrt();
    let (theta, u) = if norm > 0.0 {
        (norm, [e[0] / norm, e[1] / norm, e[2] / norm])
    } else {
        let p = dot(previous, previous).sqrt();
        if !(p > 0.0 && p.is_finite()) {
            return e;
        }
        (0.0, [previous[0] / p, previous[1] / p, previous[2] / p])
    };
    let k = ((dot(&u, previous) - theta) / std::f64::consts::TAU).round();
    if !k.is_finite() || k == 0.0 {
        return e;
    }
    let t = theta + std::f64::consts::TAU * k;
    [u[0] * t, u[1] * t, u[2] * t]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::axis_angle;

    #[test]
    fn orientation_error_is_the_rotation_vector() {
        let axis = [0.267_261_241_912_424_4, 0.534_522_483_824_848_8, 0.801_783_725_737_273_2];
        for &angle in &[0.0, 1e-9, 1e-5, 0.3, 1.5, 2.0, 3.0, std::f64::consts::PI - 1e-9] {
            let rd = axis_angle(&axis, angle);
            let e = orientation_error(&rd, &IDENTITY);
            for a in 0..3 {
                approx::assert_abs_diff_eq!(e[a], axis[a] * angle, epsilon = 1e-14);
            }
        }
    }
}
