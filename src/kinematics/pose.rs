//! A rigid placement `x_base = R·x_local + t`: `R` (rows first) maps the local frame's coordinates
//! to the base frame's, `t` \[m\] is the local origin in the base frame. Obstacles and sensed targets
//! are placed with it.

use crate::scalar::{Mat3, Scalar, Vec3, c};

/// The placement of an obstacle frame in the base frame: `x_base = rotation · x_obstacle + translation`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Rotation, rows first: maps obstacle-frame coordinates to base coordinates (its columns are the
    /// obstacle axes in the base frame).
    pub rotation: Mat3<f64>,
    /// Origin of the obstacle frame in the base frame \[m\].
    pub translation: Vec3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::identity()
    }
}

impl Pose {
    /// The obstacle frame coincides with the base frame.
    pub fn identity() -> Pose {
        Pose { rotation: crate::scalar::IDENTITY, translation: [0.0; 3] }
    }

    /// A planar pose: centre `(x, y, 0)` \[m\], rotated by `angle` \[rad\] about the base z axis.
    pub fn planar(x: f64, y: f64, angle: f64) -> Pose {
        let (s, co) = angle.sin_cos();
        Pose { rotation: [[co, -s, 0.0], [s, co, 0.0], [0.0, 0.0, 1.0]], translation: [x, y, 0.0] }
    }

    /// A base-frame point expressed in the obstacle frame: `x_local = Rᵀ (x − t)`. Generic over
    /// [`Scalar`] so that robot points carry their derivatives.
    #[inline]
    pub fn to_local<T: Scalar>(&self, x: &Vec3<T>) -> Vec3<T> {
        let d = [x[0] - c::<T>(self.translation[0]), x[1] - self.translation[1], x[2] - self.translation[2]];
        let r = &self.rotation;
        std::array::from_fn(|j| d[0] * r[0][j] + d[1] * r[1][j] + d[2] * r[2][j])
    }

    /// An obstacle-frame point expressed in the base frame: `x_base = R x + t`.
    pub fn to_base(&self, x: &Vec3<f64>) -> Vec3<f64> {
        let r = &self.rotation;
        std::array::from_fn(|i| r[i][0] * x[0] + r[i][1] * x[1] + r[i][2] * x[2] + self.translation[i])
    }
}
