//! The generic scalar every differentiated kernel is written over.
//!
//! Kinematics, task residuals, objective terms and surface functions are written once over
//! [`Scalar`], so that the same code runs on `f64` (values), [`Dual64`] (first derivatives along one
//! direction) and [`HyperDual64`] (first and mixed second derivatives along two directions).
//! num-dual implements nalgebra's `RealField` only for single-level duals, so kernels use plain
//! arithmetic (`[T; 3]` vectors, Rodrigues rotations, dot products, `sqrt`) rather than nalgebra types.
//!
//! Parameters stay `f64`; only the joint variables (and what depends on them) are dual.

pub use num_dual::{Dual64, DualNum, HyperDual64};

/// A real scalar that differentiates: `f64`, [`Dual64`], [`HyperDual64`], or any num-dual number
/// whose primitive is `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy + Send + Sync {}

impl<T: DualNum<Primitive = f64> + Copy + Send + Sync> Scalar for T {}

/// The constant `c` as a scalar.
#[inline(always)]
pub fn c<T: Scalar>(c: f64) -> T {
    T::from(c)
}

/// A 3-vector over a scalar.
pub type Vec3<T> = [T; 3];

/// A 3×3 matrix over a scalar, stored as rows: `m[row][col]`.
pub type Mat3<T> = [[T; 3]; 3];

/// Dot product `a·b`.
#[inline(always)]
pub fn dot<T: Scalar>(a: &Vec3<T>, b: &Vec3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product `a×b`.
#[inline(always)]
pub fn cross<T: Scalar>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `a − b`.
#[inline(always)]
pub fn sub<T: Scalar>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + s·b`.
#[inline(always)]
pub fn add_scaled<T: Scalar>(a: &Vec3<T>, s: T, b: &Vec3<T>) -> Vec3<T> {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// `m·v`.
#[inline(always)]
pub fn mat_vec<T: Scalar>(m: &Mat3<T>, v: &Vec3<T>) -> Vec3<T> {
    [dot(&m[0], v), dot(&m[1], v), dot(&m[2], v)]
}

/// `mᵀ·v`.
#[inline(always)]
pub fn mat_t_vec<T: Scalar>(m: &Mat3<T>, v: &Vec3<T>) -> Vec3<T> {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// `a·b` for 3×3 matrices.
#[inline(always)]
pub fn mat_mul<T: Scalar>(a: &Mat3<T>, b: &Mat3<T>) -> Mat3<T> {
    let mut out = [[T::zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

/// The matrix `a·b` where `b` is constant.
#[inline(always)]
pub fn mat_mul_f64<T: Scalar>(a: &Mat3<T>, b: &Mat3<f64>) -> Mat3<T> {
    let mut out = [[T::zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

/// Lifts a constant vector into the scalar type.
#[inline(always)]
pub fn lift3<T: Scalar>(v: &Vec3<f64>) -> Vec3<T> {
    [c(v[0]), c(v[1]), c(v[2])]
}

/// Lifts a constant matrix into the scalar type.
#[inline(always)]
pub fn lift33<T: Scalar>(m: &Mat3<f64>) -> Mat3<T> {
    [lift3(&m[0]), lift3(&m[1]), lift3(&m[2])]
}

/// The real parts of a vector.
#[inline(always)]
pub fn re3<T: Scalar>(v: &Vec3<T>) -> Vec3<f64> {
    [v[0].re(), v[1].re(), v[2].re()]
}

/// The 3×3 identity.
pub const IDENTITY: Mat3<f64> = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotation matrix of URDF roll-pitch-yaw angles: `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (fixed axes x, y, z).
pub fn rpy_matrix(rpy: [f64; 3]) -> Mat3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Rotation by `angle` \[rad\] about the unit `axis` (Rodrigues): `R = I + sin θ [a]× + (1 − cos θ) [a]×²`.
#[inline(always)]
pub fn axis_angle<T: Scalar>(axis: &Vec3<f64>, angle: T) -> Mat3<T> {
    let (s, co) = angle.sin_cos();
    axis_angle_sc(axis, s, co)
}

/// [`axis_angle`] from the sine `s` and cosine `co` of the angle.
#[inline]
pub fn axis_angle_sc<T: Scalar>(axis: &Vec3<f64>, s: T, co: T) -> Mat3<T> {
    let v = T::one() - co;
    let [x, y, z] = *axis;
    [
        [co + v * (x * x), v * (x * y) - s * z, v * (x * z) + s * y],
        [v * (x * y) + s * z, co + v * (y * y), v * (y * z) - s * x],
        [v * (x * z) - s * y, v * (y * z) + s * x, co + v * (z * z)],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rodrigues_matches_rpy_about_principal_axes() {
        for &a in &[-2.0, -0.3, 0.0, 0.7, 3.0] {
            let rz = axis_angle(&[0.0, 0.0, 1.0], a);
            let ry = axis_angle(&[0.0, 1.0, 0.0], a);
            let rx = axis_angle(&[1.0, 0.0, 0.0], a);
            let ez = rpy_matrix([0.0, 0.0, a]);
            let ey = rpy_matrix([0.0, a, 0.0]);
            let ex = rpy_matrix([a, 0.0, 0.0]);
            for i in 0..3 {
                for j in 0..3 {
                    approx::assert_abs_diff_eq!(rz[i][j], ez[i][j], epsilon = 1e-15);
                    approx::assert_abs_diff_eq!(ry[i][j], ey[i][j], epsilon = 1e-15);
                    approx::assert_abs_diff_eq!(rx[i][j], ex[i][j], epsilon = 1e-15);
                }
            }
        }
    }
}
