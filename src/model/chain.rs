//! The robot model: an immutable serial chain from a root link to a tip link.
//!
//! A [`Chain`] never changes after it is built; algorithms take it with the joint vector `q`
//! (Pinocchio's model/data split). It keeps the joints on the root→tip path in order (fixed ones
//! included) and a compiled form in which fixed joints and locked joints are folded into the constant
//! transform that precedes the next actuated joint. `q` has one entry per actuated joint, root first:
//! radians for revolute and continuous joints, metres for prismatic ones.
//!
//! Frames: the base frame is the root link's frame; every pose the library returns is expressed in it.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};
use crate::model::joint::{Joint, JointKind, Limits, Link, Origin};
use crate::scalar::{IDENTITY, Mat3, Vec3, axis_angle, mat_mul, mat_vec};

/// A constant rigid transform: `x_parent = rot · x_child + trans`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation.
    pub rot: Mat3<f64>,
    /// Translation \[m\].
    pub trans: Vec3<f64>,
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform { rot: IDENTITY, trans: [0.0; 3] };

    /// The transform of a URDF origin.
    pub fn from_origin(o: &Origin) -> Self {
        Transform { rot: o.rotation(), trans: o.xyz }
    }

    /// `self · other`.
    pub fn then(&self, other: &Transform) -> Transform {
        let t = mat_vec(&self.rot, &other.trans);
        Transform {
            rot: mat_mul(&self.rot, &other.rot),
            trans: [self.trans[0] + t[0], self.trans[1] + t[1], self.trans[2] + t[2]],
        }
    }
}

/// One actuated joint in compiled form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Transform from the previous actuated joint's (moved) frame, or the base, to this joint's frame
    /// before its motion: fixed and locked joints in between are folded in.
    pub placement: Transform,
    /// Unit joint axis in the joint frame.
    pub axis: Vec3<f64>,
    /// Whether the joint translates (prismatic) rather than rotates.
    pub prismatic: bool,
    /// Index of the joint in [`Chain::joints`].
    pub joint: usize,
    /// Structure the kinematics exploit (exact tests, precomputed here): the placement rotation is
    /// the identity; the axis is `±e_k` (`Some((a, b, ±1))` with `(k, a, b)` cyclic: the rotation
    /// mixes columns `a` and `b`).
    pub(crate) rot_identity: bool,
    pub(crate) principal: Option<(usize, usize, f64)>,
}

impl Segment {
    fn new(placement: Transform, axis: Vec3<f64>, prismatic: bool, joint: usize) -> Self {
        let rot_identity = placement.rot == IDENTITY;
        let principal = (0..3).find_map(|k| {
            let others_zero = (0..3).all(|i| i == k || axis[i] == 0.0);
            (others_zero && axis[k].abs() == 1.0).then_some(((k + 1) % 3, (k + 2) % 3, axis[k]))
        });
        Segment { placement, axis, prismatic, joint, rot_identity, principal }
    }
}

/// An immutable serial kinematic chain.
#[derive(Debug, Clone)]
pub struct Chain {
    name: String,
    joints: Vec<Joint>,
    links: Vec<Link>,
    locked: Vec<(String, f64)>,
    segments: Vec<Segment>,
    tip: Transform,
    /// Unique per [`Chain::new`] call and shared by clones (the chain is immutable): lets caches of
    /// kinematic results tell chains apart.
    id: u64,
}

/// Source of [`Chain`] ids.
static NEXT_CHAIN_ID: AtomicU64 = AtomicU64::new(1);

impl PartialEq for Chain {
    /// Equal kinematics and names (the id is not compared).
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
            && self.joints == other.joints
            && self.links == other.links
            && self.locked == other.locked
            && self.segments == other.segments
            && self.tip == other.tip
    }
}

impl Chain {
    /// The chain's identity for caches: equal for clones, different for chains built separately.
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// Builds a chain from its joints in root→tip order and the links they connect
    /// (`links[0]` the root, `links[i + 1]` the child of `joints[i]`).
    ///
    /// `locked` sets joints to a constant value: locked joints on the chain become fixed at that value;
    /// names off the chain are recorded (see [`Chain::locked`]) for joints the loader dropped.
    pub fn new(
        name: impl Into<String>,
        joints: Vec<Joint>,
        links: Vec<Link>,
        locked: Vec<(String, f64)>,
    ) -> Result<Self> {
        let name = name.into();
        if links.len() != joints.len() + 1 {
            return Err(Error::Chain(format!(
                "{} joints need {} links (root first), got {}",
                joints.len(),
                joints.len() + 1,
                links.len()
            )));
        }
        let joints = joints.into_iter().map(Joint::validated).collect::<Result<Vec<_>>>()?;
        for (i, j) in joints.iter().enumerate() {
            if j.parent != links[i].name || j.child != links[i + 1].name {
                return Err(Error::Chain(format!(
                    "joint '{}' connects '{}' -> '{}' but the chain expects '{}' -> '{}'",
                    j.name,
                    j.parent,
                    j.child,
                    links[i].name,
                    links[i + 1].name
                )));
            }
        }
        for (jn, v) in &locked {
            if !v.is_finite() {
                return Err(Error::parameter(format!("locked joint '{jn}'"), v, "a finite value"));
            }
        }
        if let Some(l) =
            links.iter().find(|l| l.collision_radius.is_some_and(|r| !(r.is_finite() && r >= 0.0)))
        {
            return Err(Error::Chain(format!("link '{}': collision radius must be finite and >= 0", l.name)));
        }
        let mut segments = Vec::new();
        let mut acc = Transform::IDENTITY;
        for (index, j) in joints.iter().enumerate() {
            acc = acc.then(&Transform::from_origin(&j.origin));
            let lock = locked.iter().find(|(n, _)| *n == j.name).map(|(_, v)| *v);
            match (j.kind, lock) {
                (JointKind::Fixed, _) => {}
                (kind, Some(v)) => {
                    let motion = if kind == JointKind::Prismatic {
                        Transform { rot: IDENTITY, trans: [j.axis[0] * v, j.axis[1] * v, j.axis[2] * v] }
                    } else {
                        Transform { rot: axis_angle(&j.axis, v), trans: [0.0; 3] }
                    };
                    acc = acc.then(&motion);
                }
                (kind, None) => {
                    segments.push(Segment::new(acc, j.axis, kind == JointKind::Prismatic, index));
                    acc = Transform::IDENTITY;
                }
            }
        }
        if segments.is_empty() {
            return Err(Error::Chain(format!("chain '{name}' has no actuated joint")));
        }
        let id = NEXT_CHAIN_ID.fetch_add(1, Ordering::Relaxed);
        Ok(Chain { name, joints, links, locked, segments, tip: acc, id })
    }

    /// A planar chain of revolute joints about z with the given link lengths \[m\] along x, limits
    /// `[−π, π]`, links named `base`, `link1`…`linkN`, `tip`, joints `joint1`…`jointN`, and the tip
    /// at the end of the last link. `radius` \[m\] is every link's collision radius.
    pub fn planar(lengths: &[f64], radius: f64) -> Result<Self> {
        if lengths.is_empty() {
            return Err(Error::parameter("lengths", "[]", "at least one link length"));
        }
        for (i, &l) in lengths.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(Error::parameter(format!("lengths[{i}]"), l, "a finite length > 0 [m]"));
            }
        }
        let n = lengths.len();
        let mut links = vec![Link::named("base")];
        let mut joints = Vec::with_capacity(n + 1);
        for i in 0..n {
            let parent = links[i].name.clone();
            let child = format!("link{}", i + 1);
            joints.push(Joint {
                name: format!("joint{}", i + 1),
                kind: JointKind::Revolute,
                parent,
                child: child.clone(),
                origin: Origin::translation([if i == 0 { 0.0 } else { lengths[i - 1] }, 0.0, 0.0]),
                axis: [0.0, 0.0, 1.0],
                limits: Some(Limits {
                    lower: -std::f64::consts::PI,
                    upper: std::f64::consts::PI,
                    velocity: 0.0,
                    effort: 0.0,
                }),
            });
            links.push(Link { name: child, inertial: None, collision_radius: Some(radius) });
        }
        joints.push(Joint {
            name: "tip_joint".into(),
            kind: JointKind::Fixed,
            parent: format!("link{n}"),
            child: "tip".into(),
            origin: Origin::translation([lengths[n - 1], 0.0, 0.0]),
            axis: [1.0, 0.0, 0.0],
            limits: None,
        });
        links.push(Link::named("tip"));
        Chain::new(format!("planar_{n}r"), joints, links, vec![])
    }

    /// The chain's name (the URDF robot name, or the builder's).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of degrees of freedom `n` (actuated, unlocked joints).
    pub fn dof(&self) -> usize {
        self.segments.len()
    }

    /// All joints on the root→tip path, fixed ones included, root first.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The links on the path: the root first, the tip last.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// The root link's name (the base frame).
    pub fn root_link(&self) -> &str {
        &self.links[0].name
    }

    /// The tip link's name.
    pub fn tip_link(&self) -> &str {
        &self.links[self.links.len() - 1].name
    }

    /// Locked joints and their values.
    pub fn locked(&self) -> &[(String, f64)] {
        &self.locked
    }

    /// The compiled actuated joints, root first.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Transform from the last actuated joint's frame to the tip frame.
    pub fn tip_placement(&self) -> &Transform {
        &self.tip
    }

    /// The `k`-th actuated joint.
    pub fn actuated_joint(&self, k: usize) -> &Joint {
        &self.joints[self.segments[k].joint]
    }

    /// Names of the actuated joints, in `q` order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.segments.iter().map(|s| self.joints[s.joint].name.as_str()).collect()
    }

    /// Position ranges of the actuated joints (see [`Joint::range`]).
    pub fn ranges(&self) -> Vec<(f64, f64)> {
        (0..self.dof()).map(|k| self.actuated_joint(k).range()).collect()
    }

    /// Collision radius \[m\] of the body that moves with actuated joint `k` (the segment from joint `k`'s
    /// origin to the next joint's origin or the tip): the largest radius among the links rigidly
    /// attached between joint `k` and the next actuated joint.
    pub fn link_radius(&self, k: usize) -> Option<f64> {
        self.body_links(k)
            .iter()
            .filter_map(|l| l.collision_radius)
            .fold(None, |acc: Option<f64>, r| Some(acc.map_or(r, |a| a.max(r))))
    }

    /// The links of the body that moves with actuated joint `k`: the links rigidly attached between
    /// joint `k` and the next actuated joint (up to the tip for the last one).
    pub fn body_links(&self, k: usize) -> &[Link] {
        let first = self.segments[k].joint + 1;
        let last = self.segments.get(k + 1).map(|s| s.joint).unwrap_or(self.joints.len());
        &self.links[first..=last]
    }

    /// The links before the first actuated joint (the base; every link when nothing is actuated).
    pub fn base_links(&self) -> &[Link] {
        let last = self.segments.first().map_or(self.joints.len(), |s| s.joint);
        &self.links[..=last.min(self.links.len().saturating_sub(1))]
    }

    /// Checks that `q` has one finite entry per degree of freedom.
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::Dimension { what: "q", expected: self.dof(), got: q.len() });
        }
        crate::error::check_finite("q", q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_chain_has_one_segment_per_link() {
        let c = Chain::planar(&[0.7, 0.5, 0.4, 0.3], 0.05).unwrap();
        assert_eq!(c.dof(), 4);
        assert_eq!(c.tip_placement().trans, [0.3, 0.0, 0.0]);
        assert_eq!(c.segments()[2].placement.trans, [0.5, 0.0, 0.0]);
        assert_eq!(c.link_radius(3), Some(0.05));
        assert!(Chain::planar(&[0.5, -1.0], 0.05).is_err());
        assert!(Chain::planar(&[0.5, f64::NAN], 0.05).is_err());
    }
}
