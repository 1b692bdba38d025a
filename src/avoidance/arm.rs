//! The arm as avoidance sees it: the capsules the constraints keep away from obstacles and from each
//! other, and the true bodies the exact clearance is measured on.
//!
//! Two models ([`Geometry`]):
//!
//! * `segments` (the paper's): link `k` is the segment from joint origin `p_k` to `p_{k+1}` (the tip
//!   for the last link) dilated by its radius `r_b,k`; the capsules are also the true bodies.
//! * `collision`: the links' URDF `<collision>` bodies ([`crate::model::bodies`]). Each body is
//!   enclosed once, at load time, by spheres and capsules fixed in the moving frame of its joint
//!   ([`crate::model::bodies::Body::enclosing`]); the constraints use those, the exact clearance the
//!   bodies themselves (primitives, meshes' convex hulls).
//!
//! Frames and units: metres; points in the base frame. A capsule fixed in frame `f` (the frame of
//! actuated joint `f` after its motion, `kinematics::forward`'s `frames[f]`) has its ends at
//! `x = R_f·x_local + p_f`. Parts: part `0` is the base (links before the first actuated joint),
//! part `k + 1` the links moving with actuated joint `k`. A sphere is a capsule with `a = b`.

use crate::error::{Error, Result};
use crate::kinematics::chainrule::PointRef;
use crate::kinematics::forward::Frame;
use crate::model::bodies::{Body, Shape};
use crate::model::chain::{Chain, Transform};
use crate::scalar::{Scalar, Vec3, c, mat_mul, mat_vec};

/// Which model of the arm's body the avoidance uses: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Geometry {
    /// The URDF `<collision>` bodies, enclosed by spheres and capsules.
    Collision,
    /// Capsules on the segments between consecutive joint origins (the paper's model).
    Segments,
}

impl Geometry {
    /// `collision` or `segments`.
    pub fn name(self) -> &'static str {
        match self {
            Geometry::Collision => "collision",
            Geometry::Segments => "segments",
        }
    }
}

/// How a capsule's ends move with the joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Anchor {
    /// From joint origin `p_k` to `p_{k+1}` (link `k` of the segment model).
    Segment(usize),
    /// Ends fixed in frame `frame` (local coordinates \[m\]).
    Attached {
        /// The frame they move with.
        frame: usize,
        /// First end, local \[m\].
        a: Vec3<f64>,
        /// Second end, local \[m\].
        b: Vec3<f64>,
    },
    /// Ends fixed in the base frame \[m\].
    Fixed {
        /// First end \[m\].
        a: Vec3<f64>,
        /// Second end \[m\].
        b: Vec3<f64>,
    },
}

/// One capsule of the arm (a sphere when its ends coincide).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmCapsule {
    /// Where its ends are.
    pub anchor: Anchor,
    /// Radius \[m\].
    pub radius: f64,
    /// The part it belongs to (`0` base, `k + 1` moved by actuated joint `k`).
    pub part: usize,
    /// The true body it encloses (index into [`ArmGeometry::bodies`]).
    pub body: usize,
}

impl ArmCapsule {
    /// The ends in the base frame at `frames`.
    #[inline]
    pub fn ends<T: Scalar>(&self, frames: &[Frame<T>]) -> (Vec3<T>, Vec3<T>) {
        match &self.anchor {
            Anchor::Segment(k) => (frames[*k].p, frames[*k + 1].p),
            Anchor::Attached { frame, a, b } => (attach(&frames[*frame], a), attach(&frames[*frame], b)),
            Anchor::Fixed { a, b } => (a.map(c::<T>), b.map(c::<T>)),
        }
    }

    /// The ends as anchored points for the chain rule ([`crate::kinematics::chainrule`]), with their
    /// positions `(a, b)` at the current frames.
    #[inline]
    pub fn point_refs(&self, a: &Vec3<f64>, b: &Vec3<f64>) -> [PointRef; 2] {
        match self.anchor {
            Anchor::Segment(k) => [PointRef::Origin(k), PointRef::Origin(k + 1)],
            Anchor::Attached { frame, .. } => {
                [PointRef::Attached { frame, x: *a }, PointRef::Attached { frame, x: *b }]
            }
            Anchor::Fixed { .. } => [PointRef::Fixed, PointRef::Fixed],
        }
    }

    /// Whether no joint moves it.
    pub fn is_fixed(&self) -> bool {
        matches!(self.anchor, Anchor::Fixed { .. })
    }
}

/// `R·x + p` of a frame on any scalar.
#[inline]
fn attach<T: Scalar>(f: &Frame<T>, x: &Vec3<f64>) -> Vec3<T> {
    std::array::from_fn(|i| f.r[i][0] * x[0] + f.r[i][1] * x[1] + f.r[i][2] * x[2] + f.p[i])
}

/// A true body of the arm for exact distances.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmBody {
    /// The part it belongs to.
    pub part: usize,
    /// The link it belongs to (URDF name, or `link<k>` for the segment model).
    pub link: String,
    /// What it is.
    pub kind: BodyKind,
}

/// The geometry of an [`ArmBody`].
#[derive(Debug, Clone, PartialEq)]
pub enum BodyKind {
    /// The capsule [`ArmGeometry::capsules`]`[index]` itself (segment model).
    Capsule(usize),
    /// A collision shape with its placement in its part's frame (shape → frame `k` for part `k + 1`,
    /// → base for part 0).
    Shape {
        /// The shape.
        shape: Shape,
        /// Shape frame → part frame.
        origin: Transform,
    },
}

/// A body placed in the base frame, ready for an exact distance query.
#[derive(Debug, Clone, Copy)]
pub enum Placed<'a> {
    /// A capsule (a sphere when `a = b`) \[m\].
    Capsule {
        /// First end \[m\].
        a: Vec3<f64>,
        /// Second end \[m\].
        b: Vec3<f64>,
        /// Radius \[m\].
        radius: f64,
    },
    /// A box, cylinder or mesh hull placed by `pose` (shape → base).
    Shape {
        /// The shape.
        shape: &'a Shape,
        /// Shape frame → base frame.
        pose: Transform,
    },
}

/// The arm's body model for avoidance (see the [module documentation](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmGeometry {
    kind: Geometry,
    dof: usize,
    capsules: Vec<ArmCapsule>,
    bodies: Vec<ArmBody>,
    /// Per part: the names of its links joined by `+`.
    parts: Vec<String>,
}

impl Default for ArmGeometry {
    /// No body at all (a scene without a robot).
    fn default() -> Self {
        ArmGeometry {
            kind: Geometry::Segments,
            dof: 0,
            capsules: vec![],
            bodies: vec![],
            parts: vec!["base".into()],
        }
    }
}

impl ArmGeometry {
    /// The segment model: link `k` from `p_k` to `p_{k+1}` with radius `radii[k]` \[m\]
    /// (`radii.len()` links).
    pub fn segments(chain: &Chain, radii: &[f64]) -> Self {
        let n = radii.len();
        let capsules = (0..n)
            .map(|k| ArmCapsule { anchor: Anchor::Segment(k), radius: radii[k], part: k + 1, body: k })
            .collect();
        let bodies = (0..n)
            .map(|k| ArmBody { part: k + 1, link: part_name(chain, k + 1), kind: BodyKind::Capsule(k) })
            .collect();
        ArmGeometry {
            kind: Geometry::Segments,
            dof: n,
            capsules,
            bodies,
            parts: (0..=n).map(|p| part_name(chain, p)).collect(),
        }
    }

    /// The collision model from bodies per part (as [`crate::model::bodies::load_bodies`] returns
    /// them: `chain.dof() + 1` lists): each body enclosed by spheres and capsules (checked). Errors
    /// when no body moves (nothing to avoid with) or when a body cannot be enclosed.
    pub fn collision(chain: &Chain, parts: &[Vec<Body>]) -> Result<Self> {
        let n = chain.dof();
        if parts.len() != n + 1 {
            return Err(Error::parameter(
                "collision bodies",
                format!("{} parts", parts.len()),
                format!("{} parts (base + one per joint)", n + 1),
            ));
        }
        let mut capsules = vec![];
        let mut bodies = vec![];
        for (part, list) in parts.iter().enumerate() {
            for body in list {
                let enc = body.enclosing()?;
                let index = bodies.len();
                let anchor = |a: Vec3<f64>, b: Vec3<f64>| {
                    if part == 0 {
                        Anchor::Fixed { a, b }
                    } else {
                        Anchor::Attached { frame: part - 1, a, b }
                    }
                };
                for (centre, r) in &enc.spheres {
                    capsules.push(ArmCapsule {
                        anchor: anchor(*centre, *centre),
                        radius: *r,
                        part,
                        body: index,
                    });
                }
                for (a, b, r) in &enc.capsules {
                    capsules.push(ArmCapsule { anchor: anchor(*a, *b), radius: *r, part, body: index });
                }
                bodies.push(ArmBody {
                    part,
                    link: body.link.clone(),
                    kind: BodyKind::Shape { shape: body.shape.clone(), origin: body.origin },
                });
            }
        }
        if capsules.iter().all(ArmCapsule::is_fixed) {
            return Err(Error::parameter(
                "robot.geometry",
                "collision",
                "links with <collision> bodies after the first joint, or geometry = \"segments\"",
            ));
        }
        Ok(ArmGeometry {
            kind: Geometry::Collision,
            dof: n,
            capsules,
            bodies,
            parts: (0..=n).map(|p| part_name(chain, p)).collect(),
        })
    }

    /// Which model this is.
    pub fn kind(&self) -> Geometry {
        self.kind
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The capsules the constraints use.
    pub fn capsules(&self) -> &[ArmCapsule] {
        &self.capsules
    }

    /// The true bodies.
    pub fn bodies(&self) -> &[ArmBody] {
        &self.bodies
    }

    /// The name of part `p` (its links joined by `+`; `base` for part 0 without links).
    pub fn part(&self, p: usize) -> &str {
        &self.parts[p]
    }

    /// The capsules moved by the listed links (link `k` = part `k + 1`), in order; errors for a
    /// link index out of range.
    pub fn link_capsules(&self, links: &[usize]) -> Result<Vec<usize>> {
        let mut out = vec![];
        for &k in links {
            if k >= self.dof {
                return Err(Error::parameter("link", k, format!("a link index in 0..{}", self.dof)));
            }
            out.extend((0..self.capsules.len()).filter(|&i| self.capsules[i].part == k + 1));
        }
        Ok(out)
    }

    /// Every capsule a joint moves.
    pub fn moving_capsules(&self) -> Vec<usize> {
        (0..self.capsules.len()).filter(|&i| !self.capsules[i].is_fixed()).collect()
    }

    /// `link_x – link_y` of a pair of bodies.
    pub fn pair_name(&self, (x, y): (usize, usize)) -> String {
        format!("{} – {}", self.bodies[x].link, self.bodies[y].link)
    }

    /// Body `i` placed at `frames`.
    pub fn placed(&self, i: usize, frames: &[Frame<f64>]) -> Placed<'_> {
        let body = &self.bodies[i];
        match &body.kind {
            BodyKind::Capsule(c) => {
                let cap = &self.capsules[*c];
                let (a, b) = cap.ends(frames);
                Placed::Capsule { a, b, radius: cap.radius }
            }
            BodyKind::Shape { shape, origin } => {
                let pose = if body.part == 0 { *origin } else { compose(&frames[body.part - 1], origin) };
                match shape {
                    Shape::Sphere { radius } => {
                        Placed::Capsule { a: pose.trans, b: pose.trans, radius: *radius }
                    }
                    Shape::Capsule { half_length: h, radius } => Placed::Capsule {
                        a: apply(&pose, &[0.0, 0.0, -h]),
                        b: apply(&pose, &[0.0, 0.0, *h]),
                        radius: *radius,
                    },
                    _ => Placed::Shape { shape, pose },
                }
            }
        }
    }
}

/// `frame ∘ origin`: shape → base.
fn compose(f: &Frame<f64>, o: &Transform) -> Transform {
    Transform { rot: mat_mul(&f.r, &o.rot), trans: attach(f, &o.trans) }
}

fn apply(t: &Transform, x: &Vec3<f64>) -> Vec3<f64> {
    let v = mat_vec(&t.rot, x);
    std::array::from_fn(|i| v[i] + t.trans[i])
}

/// The links of part `p` joined by `+` (`base` when the base has no link name).
fn part_name(chain: &Chain, p: usize) -> String {
    let links = if p == 0 { chain.base_links() } else { chain.body_links(p - 1) };
    let names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();
    if names.is_empty() {
        if p == 0 { "base".into() } else { format!("link{}", p - 1) }
    } else {
        names.join("+")
    }
}
