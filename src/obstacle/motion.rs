//! Obstacle poses over time (paper section 5: the obstacle's rotation and translation are updated at
//! every sample).
//!
//! A [`Pose`] places an obstacle frame in the base frame: `x_base = R·x_obstacle + t`. A [`Motion`]
//! gives the pose at time `t` [s]; built-in motions are [`Static`], [`CosineBlend`] (the reference
//! scenarios' moving rectangle) and piecewise-linear [`Waypoints`]. Time-varying motions interpolate
//! [`PoseParams`] — translation `xyz` [m] and URDF roll-pitch-yaw angles `rpy` [rad],
//! `R = Rz(yaw)·Ry(pitch)·Rx(roll)` — component by component. For planar poses (roll = pitch = 0)
//! this is exactly the interpolation of `(x, y, angle)` used by the paper notes; in 3-D it is a smooth
//! path between the end orientations but not the shortest (geodesic) one.

use crate::error::{Error, Result};
use crate::scalar::{Mat3, Scalar, Vec3, c, rpy_matrix};

/// The placement of an obstacle frame in the base frame: `x_base = rotation · x_obstacle + translation`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Rotation, rows first: maps obstacle-frame coordinates to base coordinates (its columns are the
    /// obstacle axes in the base frame).
    pub rotation: Mat3<f64>,
    /// Origin of the obstacle frame in the base frame [m].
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

    /// A planar pose: centre `(x, y, 0)` [m], rotated by `angle` [rad] about the base z axis.
    pub fn planar(x: f64, y: f64, angle: f64) -> Pose {
        let (s, co) = angle.sin_cos();
        Pose { rotation: [[co, -s, 0.0], [s, co, 0.0], [0.0, 0.0, 1.0]], translation: [x, y, 0.0] }
    }

    /// The pose of the parameters `xyz` [m], `rpy` [rad] (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`).
    pub fn from_params(p: &PoseParams) -> Pose {
        Pose { rotation: rpy_matrix(p.rpy), translation: p.xyz }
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

/// Interpolable pose parameters: translation `xyz` [m] and URDF roll-pitch-yaw `rpy` [rad]
/// (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`). A planar pose `(x, y, angle)` is `xyz = (x, y, 0)`,
/// `rpy = (0, 0, angle)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseParams {
    /// Translation [m].
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw [rad].
    #[serde(default)]
    pub rpy: [f64; 3],
}

impl PoseParams {
    /// The planar parameters: centre `(x, y)` [m], angle about z [rad].
    pub fn planar(x: f64, y: f64, angle: f64) -> PoseParams {
        PoseParams { xyz: [x, y, 0.0], rpy: [0.0, 0.0, angle] }
    }

    /// `self + s (other − self)`, component by component.
    pub fn lerp(&self, other: &PoseParams, s: f64) -> PoseParams {
        PoseParams {
            xyz: std::array::from_fn(|i| self.xyz[i] + s * (other.xyz[i] - self.xyz[i])),
            rpy: std::array::from_fn(|i| self.rpy[i] + s * (other.rpy[i] - self.rpy[i])),
        }
    }

    /// The pose of these parameters ([`Pose::from_params`]).
    pub fn pose(&self) -> Pose {
        Pose::from_params(self)
    }

    fn check(&self, name: &str) -> Result<()> {
        crate::error::check_finite(&format!("{name}.xyz"), &self.xyz)?;
        crate::error::check_finite(&format!("{name}.rpy"), &self.rpy)
    }
}

/// The pose of an obstacle over time.
///
/// Object-safe (use `Box<dyn Motion>` / `Arc<dyn Motion>`); `t` is the time in seconds, the sample
/// `k` being evaluated at `t_k = k·dt`.
pub trait Motion: Send + Sync + std::fmt::Debug {
    /// The obstacle frame's pose in the base frame at time `t` [s].
    fn pose(&self, t: f64) -> Pose;
}

/// A fixed obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Static(pub Pose);

impl Motion for Static {
    fn pose(&self, _t: f64) -> Pose {
        self.0
    }
}

/// The reference scenarios' moving obstacle: `p(t) = p₀ + s(t)(p₁ − p₀)` on the [`PoseParams`], with
/// `s(t) = ½ − ½ cos(π (t − t₀)/(t₁ − t₀))` clamped to `[0, 1]` (so the pose is `p₀` before `t₀`, `p₁`
/// after `t₁`, with zero velocity at both ends). The moving rectangle goes from centre (2.0, 2.1),
/// angle 0.6 rad to centre (1.1, 1.0), angle −0.5 rad between `t₀ = 0.2 s` and `t₁ = 2.2 s`
/// ([`CosineBlend::paper_rectangle`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineBlend {
    from: PoseParams,
    to: PoseParams,
    t0: f64,
    t1: f64,
}

impl CosineBlend {
    /// A blend from `from` at `t0` to `to` at `t1` [s]; needs finite parameters and `t1 > t0`.
    pub fn new(from: PoseParams, to: PoseParams, t0: f64, t1: f64) -> Result<CosineBlend> {
        from.check("from")?;
        to.check("to")?;
        crate::error::check_finite("t0", &[t0])?;
        crate::error::check_finite("t1", &[t1])?;
        if t1 <= t0 {
            return Err(Error::parameter("t1", t1, format!("a time [s] after t0 = {t0}")));
        }
        Ok(CosineBlend { from, to, t0, t1 })
    }

    /// The paper notes' moving rectangle pose: (2.0, 2.1), 0.6 rad → (1.1, 1.0), −0.5 rad over
    /// `t ∈ [0.2, 2.2]` s.
    pub fn paper_rectangle() -> CosineBlend {
        CosineBlend {
            from: PoseParams::planar(2.0, 2.1, 0.6),
            to: PoseParams::planar(1.1, 1.0, -0.5),
            t0: 0.2,
            t1: 2.2,
        }
    }

    /// The blending factor `s(t) = ½ − ½ cos(π (t − t₀)/(t₁ − t₀))`, clamped to `[0, 1]`.
    pub fn blend(&self, t: f64) -> f64 {
        let u = ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0);
        0.5 - 0.5 * (std::f64::consts::PI * u).cos()
    }

    /// The interpolated parameters at `t` [s].
    pub fn params(&self, t: f64) -> PoseParams {
        self.from.lerp(&self.to, self.blend(t))
    }

    /// Start parameters.
    pub fn from(&self) -> &PoseParams {
        &self.from
    }

    /// End parameters.
    pub fn to(&self) -> &PoseParams {
        &self.to
    }

    /// Start and end times `(t0, t1)` [s].
    pub fn times(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }
}

impl Motion for CosineBlend {
    fn pose(&self, t: f64) -> Pose {
        self.params(t).pose()
    }
}

/// Piecewise-linear interpolation of [`PoseParams`] between waypoints at strictly increasing times
/// [s]; the first (last) pose is held before the first (after the last) time.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    times: Vec<f64>,
    poses: Vec<PoseParams>,
}

impl Waypoints {
    /// Waypoints `poses[i]` at `times[i]`: at least one, equal lengths, finite values, times strictly
    /// increasing.
    pub fn new(times: Vec<f64>, poses: Vec<PoseParams>) -> Result<Waypoints> {
        if times.is_empty() {
            return Err(Error::parameter("waypoints.times", "[]", "at least one waypoint"));
        }
        if poses.len() != times.len() {
            return Err(Error::Dimension {
                what: "waypoints.poses",
                expected: times.len(),
                got: poses.len(),
            });
        }
        crate::error::check_finite("waypoints.times", &times)?;
        for (i, p) in poses.iter().enumerate() {
            p.check(&format!("waypoints.poses[{i}]"))?;
        }
        if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::parameter(
                format!("waypoints.times[{}]", i + 1),
                times[i + 1],
                format!("times strictly increasing: a value > times[{i}] = {}", times[i]),
            ));
        }
        Ok(Waypoints { times, poses })
    }

    /// The interpolated parameters at `t` [s].
    pub fn params(&self, t: f64) -> PoseParams {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return self.poses[0];
        }
        if t >= self.times[n - 1] {
            return self.poses[n - 1];
        }
        // first index with times[k] > t; 1 ≤ k ≤ n − 1 here
        let k = self.times.partition_point(|&ti| ti <= t);
        let (ta, tb) = (self.times[k - 1], self.times[k]);
        self.poses[k - 1].lerp(&self.poses[k], (t - ta) / (tb - ta))
    }

    /// The waypoint times [s].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The waypoint poses.
    pub fn poses(&self) -> &[PoseParams] {
        &self.poses
    }
}

impl Motion for Waypoints {
    fn pose(&self, t: f64) -> Pose {
        self.params(t).pose()
    }
}

/// A motion as stated in a scenario file (TOML/JSON), tagged by `kind`; [`MotionSpec::build`] checks
/// it and returns the [`Motion`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionSpec {
    /// A fixed pose ([`Static`]).
    Static {
        /// The pose parameters.
        pose: PoseParams,
    },
    /// A [`CosineBlend`].
    CosineBlend {
        /// Pose at and before `t0`.
        from: PoseParams,
        /// Pose at and after `t1`.
        to: PoseParams,
        /// Start time [s].
        t0: f64,
        /// End time [s], `> t0`.
        t1: f64,
    },
    /// [`Waypoints`].
    Waypoints {
        /// Strictly increasing times [s].
        times: Vec<f64>,
        /// One pose per time.
        poses: Vec<PoseParams>,
    },
}

impl MotionSpec {
    /// Checks the specification and builds the motion.
    pub fn build(&self) -> Result<Box<dyn Motion>> {
        Ok(match self {
            MotionSpec::Static { pose } => {
                pose.check("pose")?;
                Box::new(Static(pose.pose()))
            }
            MotionSpec::CosineBlend { from, to, t0, t1 } => Box::new(CosineBlend::new(*from, *to, *t0, *t1)?),
            MotionSpec::Waypoints { times, poses } => Box::new(Waypoints::new(times.clone(), poses.clone())?),
        })
    }
}
