//! Joints and links of a serial chain, as URDF describes them.
//!
//! Conventions (URDF): a joint's `origin` places the joint frame in its parent link's frame by a
//! translation `xyz` \[m\] followed by a fixed-axis roll-pitch-yaw rotation `rpy` \[rad\],
//! `R = Rz(yaw)·Ry(pitch)·Rx(roll)`. The joint then moves the child frame by a rotation of `q` \[rad\]
//! about `axis` (revolute, continuous) or a translation of `q` \[m\] along `axis` (prismatic); the axis is
//! expressed in the joint frame and stored normalised.

use crate::error::{Error, Result};
use crate::scalar::{Mat3, Vec3, rpy_matrix};

/// The kind of a joint: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, bounded by limits \[rad\].
    Revolute,
    /// Rotation about the axis without limits \[rad\].
    Continuous,
    /// Translation along the axis, bounded by limits \[m\].
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointKind {
    /// Whether the joint has a degree of freedom.
    pub fn is_actuated(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// The URDF name of the kind.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// Joint limits: position range [rad or m], velocity [rad/s or m/s] and effort [N·m or N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Lower position bound.
    pub lower: f64,
    /// Upper position bound.
    pub upper: f64,
    /// Velocity bound (0 when unknown).
    pub velocity: f64,
    /// Effort bound (0 when unknown).
    pub effort: f64,
}

/// A rigid transform given as URDF gives it: translation `xyz` \[m\] then rotation `rpy` \[rad\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Origin {
    /// Translation \[m\].
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw \[rad\].
    pub rpy: [f64; 3],
}

impl Origin {
    /// A pure translation.
    pub fn translation(xyz: [f64; 3]) -> Self {
        Origin { xyz, rpy: [0.0; 3] }
    }

    /// The rotation matrix of `rpy`.
    pub fn rotation(&self) -> Mat3<f64> {
        rpy_matrix(self.rpy)
    }
}

/// One joint of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// The parent link's name.
    pub parent: String,
    /// The child link's name.
    pub child: String,
    /// Placement of the joint frame in the parent link frame.
    pub origin: Origin,
    /// Unit axis in the joint frame (ignored for fixed joints).
    pub axis: Vec3<f64>,
    /// Limits, where the kind has them.
    pub limits: Option<Limits>,
}

impl Joint {
    /// Checks the joint on its own: finite origin, non-zero finite axis (normalised on return),
    /// limits where the kind needs them with `lower ≤ upper`.
    pub(crate) fn validated(mut self) -> Result<Self> {
        let bad = |what: &str, msg: String| Error::Chain(format!("joint '{}': {what}: {msg}", self.name));
        if self.origin.xyz.iter().chain(self.origin.rpy.iter()).any(|v| !v.is_finite()) {
            return Err(bad(
                "origin",
                format!("xyz {:?} rpy {:?} must be finite", self.origin.xyz, self.origin.rpy),
            ));
        }
        if self.kind.is_actuated() {
            let norm = self.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
            if !norm.is_finite() || norm < 1e-12 {
                return Err(bad("axis", format!("{:?} must be a finite non-zero vector", self.axis)));
            }
            self.axis = [self.axis[0] / norm, self.axis[1] / norm, self.axis[2] / norm];
        }
        match (self.kind, self.limits) {
            (JointKind::Revolute | JointKind::Prismatic, None) => {
                return Err(bad(
                    "limit",
                    format!("a {} joint needs <limit lower=.. upper=..>", self.kind.name()),
                ));
            }
            (kind, Some(l))
                if kind != JointKind::Continuous
                    && !(l.lower.is_finite() && l.upper.is_finite() && l.lower <= l.upper) =>
            {
                return Err(bad(
                    "limit",
                    format!("lower {} upper {}: need finite lower <= upper", l.lower, l.upper),
                ));
            }
            _ => {}
        }
        Ok(self)
    }

    /// The position range used for sampling and limit terms: the limits, or `[−π, π]` for
    /// continuous joints and joints without limits.
    pub fn range(&self) -> (f64, f64) {
        match (self.kind, self.limits) {
            (JointKind::Continuous, _) | (_, None) => (-std::f64::consts::PI, std::f64::consts::PI),
            (_, Some(l)) => (l.lower, l.upper),
        }
    }
}

/// Mass properties of a link: mass \[kg\], centre of mass \[m\] and inertia tensor about the centre of
/// mass \[kg·m²\], both in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the link frame \[m\].
    pub com: Vec3<f64>,
    /// Rotation of the inertia frame in the link frame.
    pub rotation: Mat3<f64>,
    /// Inertia tensor about the centre of mass, in the inertia frame \[kg·m²\].
    pub inertia: Mat3<f64>,
}

/// A link of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The link's name.
    pub name: String,
    /// Mass properties, if the description has them.
    pub inertial: Option<Inertial>,
    /// Radius \[m\] of the link's collision capsule, if the description gives a cylinder, capsule or
    /// sphere collision element.
    pub collision_radius: Option<f64>,
}

impl Link {
    /// A link with a name only.
    pub fn named(name: impl Into<String>) -> Self {
        Link { name: name.into(), inertial: None, collision_radius: None }
    }
}
