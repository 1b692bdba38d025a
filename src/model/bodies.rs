//! Link collision bodies read from the URDF `<collision>` elements, and enclosing spheres/capsules.
//!
//! # What is read
//!
//! Every `<collision>` of every link on the chain (links off the chain, such as the Panda's fingers,
//! are not read). Geometries: `<sphere>`, `<cylinder>`, `<capsule>` (urdf-rs parses it: `length` is
//! the length of the cylindrical part), `<box>` and `<mesh>` (STL, binary or ASCII, read with
//! `stl_io`; `scale` honoured). A cylinder and two spheres of the same link with the cylinder's radius
//! (to 1e-9 relative) centred at its two end centres (to 1e-6 m) are the franka_ros way of writing a
//! capsule: they become one [`Shape::Capsule`]. A mesh is replaced by its convex hull
//! (parry3d-f64's `try_convex_hull`), kept as points and triangles ([`Shape::Mesh`]).
//!
//! # Frames and units
//!
//! Metres. Shapes are centred on their local origin; cylinders and capsules have their axis along
//! local `z`; a mesh's points are the file's coordinates times `scale`. [`Body::origin`] maps shape
//! coordinates to the **moving frame of the actuated joint** the link moves with
//! (`kinematics::forward`'s `frames[k]`, which is the URDF frame of the joint's child link):
//! `x_joint = origin.rot · x_shape + origin.trans`, with
//! `origin = T(fixed/locked joints from the actuated joint's child link to the link) · T(<collision><origin>)`.
//! Links before the first actuated joint are given in the base (root link) frame.
//!
//! [`load_bodies`] returns one list per part that moves rigidly: index `0` is the base (links before
//! actuated joint 0), index `k + 1` the links moving with actuated joint `k` ([`Chain::body_links`]).
//!
//! # Enclosing sets
//!
//! [`Body::enclosing`] returns spheres and capsules, in the joint frame, whose union contains the
//! body: a sphere or capsule is itself; a cylinder of radius `r`, half-length `h` is the capsule of
//! the same axis segment and radius. Boxes and meshes are convex polytopes `P` with vertices `V` and
//! edges `E`; for each direction `u` among the principal axes of `V` (eigenvectors of their
//! covariance; for a box these are its axes) and the coordinate axes, and each piece count
//! `m = 1…MAX_PIECES`, `P` is cut into `m` slabs of equal width along `u`. Each slab
//! `P ∩ {t₀ ≤ u·x ≤ t₁}` is convex with vertices in `V ∩ slab` plus the points where edges of `E`
//! cross the planes `u·x = t₀, t₁`; it is enclosed by one capsule whose axis direction `w` is the best
//! (smallest volume) among the slab's own principal axes and the candidates above (so a flat disc is
//! cut into strips along its diameter). For a direction `w`, the radius `r` is that of the smallest
//! circle enclosing the slab's points projected on the plane `⊥ w` (Welzl) and the segment `[a, b]`
//! (axial coordinates) is the shortest keeping each point inside: `a = minᵢ(tᵢ + √(r² − dᵢ²))`,
//! `b = maxᵢ(tᵢ − √(r² − dᵢ²))` (`dᵢ` the point's distance to the axis; `a ≥ b` gives a sphere). A
//! capsule containing a slab's vertices contains the convex slab, so the union contains `P`. The
//! `(u, m)` with the smallest enclosing volume is kept.
//!
//! The enclosing volume is the **sum** of the primitives' volumes (`πr²L + 4/3·πr³` for a capsule of
//! segment length `L`), an upper bound of the union's; [`Enclosing::volume_ratio`] divides it by the
//! body's volume (a mesh's hull volume). At load time every check point (box corners, hull vertices,
//! 64 samples on each cylinder rim) is verified to be within the union to 1e-12 m.

use std::path::{Path, PathBuf};

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder};

use crate::error::{Error, Result};
use crate::model::chain::{Chain, Transform};
use crate::model::joint::{JointKind, Origin};
use crate::scalar::{IDENTITY, Vec3, axis_angle, mat_vec};

/// The largest number of primitives in an enclosing set of a box or mesh.
pub const MAX_PIECES: usize = 6;

/// Tolerance of the containment check \[m\].
pub const CONTAINMENT_TOLERANCE: f64 = 1e-12;

/// The geometry of one collision body, in its own frame (see the [module documentation](self)).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A ball centred at the origin.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// The segment from `(0, 0, −half_length)` to `(0, 0, half_length)` dilated by `radius`.
    Capsule {
        /// Half the segment's length \[m\].
        half_length: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// A cylinder along `z` from `−half_length` to `half_length`.
    Cylinder {
        /// Half the length \[m\].
        half_length: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// An axis-aligned box `|x_i| ≤ half_extents[i]`.
    Box {
        /// Half the side lengths \[m\].
        half_extents: [f64; 3],
    },
    /// The convex hull of a mesh: its vertices and outward-oriented triangles (indices into `points`).
    Mesh {
        /// Hull vertices \[m\].
        points: Vec<[f64; 3]>,
        /// Hull triangles, counter-clockwise seen from outside.
        triangles: Vec<[u32; 3]>,
    },
}

impl Shape {
    /// The shape's kind: `sphere`, `capsule`, `cylinder`, `box` or `mesh`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Capsule { .. } => "capsule",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Box { .. } => "box",
            Shape::Mesh { .. } => "mesh",
        }
    }

    /// The volume \[m³\] (a mesh: its hull's).
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            Shape::Capsule { half_length, radius } => capsule_volume(2.0 * half_length, *radius),
            Shape::Cylinder { half_length, radius } => PI * radius * radius * 2.0 * half_length,
            Shape::Box { half_extents: e } => 8.0 * e[0] * e[1] * e[2],
            Shape::Mesh { points, triangles } => hull_volume(points, triangles),
        }
    }

    /// The mesh hull as a parry polyhedron (`None` for the other shapes).
    pub fn convex_polyhedron(&self) -> Option<ConvexPolyhedron> {
        match self {
            Shape::Mesh { points, triangles } => {
                ConvexPolyhedron::from_convex_mesh(points.iter().map(|p| vector(*p)).collect(), triangles)
            }
            _ => None,
        }
    }

    /// Euclidean distance \[m\] from point `p` (shape frame) to the solid shape, `0` inside, by parry's
    /// point queries.
    pub fn distance_to_point(&self, p: [f64; 3]) -> f64 {
        let id = Pose::IDENTITY;
        let pt = vector(p);
        match self {
            Shape::Sphere { radius } => Ball::new(*radius).distance_to_point(&id, pt, true),
            Shape::Capsule { half_length, radius } => {
                Capsule::new_z(*half_length, *radius).distance_to_point(&id, pt, true)
            }
            Shape::Cylinder { half_length, radius } => {
                // parry's cylinder is along y: rotate z (ours) onto y.
                let q = vector([p[0], p[2], -p[1]]);
                Cylinder::new(*half_length, *radius).distance_to_point(&id, q, true)
            }
            Shape::Box { half_extents: e } => Cuboid::new(vector(*e)).distance_to_point(&id, pt, true),
            Shape::Mesh { .. } => {
                self.convex_polyhedron().map_or(f64::NAN, |h| h.distance_to_point(&id, pt, true))
            }
        }
    }

    /// A short description of the size: `r 0.09`, `r 0.09 L 0.283`, `1 x 2 x 3`, `152 hull vertices`.
    pub fn size(&self) -> String {
        match self {
            Shape::Sphere { radius } => format!("r {}", short(*radius)),
            Shape::Capsule { half_length, radius } | Shape::Cylinder { half_length, radius } => {
                format!("r {} L {}", short(*radius), short(2.0 * half_length))
            }
            Shape::Box { half_extents: e } => {
                format!("{} x {} x {}", short(2.0 * e[0]), short(2.0 * e[1]), short(2.0 * e[2]))
            }
            Shape::Mesh { points, triangles } => {
                format!("hull {} vertices, {} triangles", points.len(), triangles.len())
            }
        }
    }

    /// Points whose inclusion proves that an enclosing set contains the shape (polytope vertices),
    /// or samples of it (cylinder rims); in the shape frame.
    pub fn check_points(&self) -> Vec<[f64; 3]> {
        match self {
            Shape::Sphere { .. } => vec![[0.0; 3]],
            Shape::Capsule { half_length: h, .. } => vec![[0.0, 0.0, -h], [0.0, 0.0, *h]],
            Shape::Cylinder { half_length: h, radius: r } => (0..64)
                .flat_map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 64.0;
                    let (s, c) = a.sin_cos();
                    [[r * c, r * s, -h], [r * c, r * s, *h]]
                })
                .collect(),
            Shape::Box { half_extents } => box_corners(half_extents).to_vec(),
            Shape::Mesh { points, .. } => points.clone(),
        }
    }
}

/// One collision body of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The link it belongs to.
    pub link: String,
    /// Shape frame → moving frame of the link's actuated joint (or the base frame).
    pub origin: Transform,
    /// The geometry.
    pub shape: Shape,
    /// Where it came from: `mesh package://…/link1.stl`, `cylinder + 2 spheres`, `box`…
    pub source: String,
}

/// Spheres and capsules whose union contains a body; in the moving frame of the body's joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Enclosing {
    /// `(centre, radius)` \[m\].
    pub spheres: Vec<([f64; 3], f64)>,
    /// `(a, b, radius)`: the segment `ab` dilated by `radius` \[m\].
    pub capsules: Vec<([f64; 3], [f64; 3], f64)>,
    /// The enclosed body's volume \[m³\].
    pub body_volume: f64,
}

impl Enclosing {
    /// The sum of the primitives' volumes \[m³\] (an upper bound of the union's volume).
    pub fn volume(&self) -> f64 {
        let s: f64 = self.spheres.iter().map(|(_, r)| capsule_volume(0.0, *r)).sum();
        let c: f64 = self.capsules.iter().map(|(a, b, r)| capsule_volume(dist(a, b), *r)).sum();
        s + c
    }

    /// [`Enclosing::volume`] / the body's volume (≥ 1 up to rounding).
    pub fn volume_ratio(&self) -> f64 {
        self.volume() / self.body_volume
    }

    /// `min` over the primitives of (distance from `p` to the centre or segment − radius) \[m\]: `≤ 0`
    /// inside the union.
    pub fn excess(&self, p: &[f64; 3]) -> f64 {
        let s = self.spheres.iter().map(|(c, r)| dist(p, c) - r);
        let c = self.capsules.iter().map(|(a, b, r)| dist(p, &closest_on_segment(p, a, b)) - r);
        s.chain(c).fold(f64::INFINITY, f64::min)
    }

    /// A short description: `1 capsule (r 0.07, L 0.2), volume ratio 1.43`.
    pub fn describe(&self) -> String {
        let mut parts: Vec<String> =
            self.spheres.iter().map(|(_, r)| format!("sphere r {}", short(*r))).collect();
        parts.extend(
            self.capsules.iter().map(|(a, b, r)| format!("capsule r {} L {}", short(*r), short(dist(a, b)))),
        );
        format!("{}; volume ratio {:.3}", parts.join(", "), self.volume_ratio())
    }
}

impl Body {
    /// A point of the shape frame in the joint frame.
    pub fn to_joint(&self, p: &[f64; 3]) -> [f64; 3] {
        apply(&self.origin, p)
    }

    /// The enclosing spheres and capsules (see the [module documentation](self)), checked to contain
    /// every check point of the shape to [`CONTAINMENT_TOLERANCE`].
    pub fn enclosing(&self) -> Result<Enclosing> {
        let (spheres, capsules) = match &self.shape {
            Shape::Sphere { radius } => (vec![([0.0; 3], *radius)], vec![]),
            Shape::Capsule { half_length: h, radius } | Shape::Cylinder { half_length: h, radius } => {
                (vec![], vec![([0.0, 0.0, -h], [0.0, 0.0, *h], *radius)])
            }
            Shape::Box { half_extents } => {
                let v = box_corners(half_extents).to_vec();
                let edges = box_edges();
                fit_polytope(&v, &edges)
            }
            Shape::Mesh { points, triangles } => {
                let mut edges: Vec<(usize, usize)> = triangles
                    .iter()
                    .flat_map(|t| {
                        let t = t.map(|i| i as usize);
                        [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
                    })
                    .map(|(a, b)| (a.min(b), a.max(b)))
                    .collect();
                edges.sort_unstable();
                edges.dedup();
                fit_polytope(points, &edges)
            }
        };
        let enc = Enclosing {
            spheres: spheres.into_iter().map(|(c, r)| (self.to_joint(&c), r)).collect(),
            capsules: capsules
                .into_iter()
                .map(|(a, b, r)| (self.to_joint(&a), self.to_joint(&b), r))
                .collect(),
            body_volume: self.shape.volume(),
        };
        let worst = self
            .shape
            .check_points()
            .iter()
            .map(|p| enc.excess(&self.to_joint(p)))
            .fold(f64::NEG_INFINITY, f64::max);
        if worst.is_nan() || worst > CONTAINMENT_TOLERANCE {
            return Err(Error::parameter(
                format!("enclosing set of link '{}' ({})", self.link, self.source),
                worst,
                format!("a check point at most {CONTAINMENT_TOLERANCE} m outside the spheres and capsules"),
            ));
        }
        Ok(enc)
    }
}

/// Loads the collision bodies of the links on `chain` from the URDF text it was loaded from.
///
/// Returns `chain.dof() + 1` lists: `[0]` the base (links before actuated joint 0, in the base
/// frame), `[k + 1]` the links moving with actuated joint `k`. `source` names the document in
/// messages. `package://NAME/rest` is looked up as `<root>/NAME/rest` for each root of
/// `package_path` in order; `file://` paths are absolute; other filenames are relative to `base_dir`
/// (the current directory when `None`).
///
/// Errors: a mesh found nowhere ([`Error::MeshNotFound`], naming every path tried); an unreadable,
/// empty or flat mesh, a radius or length that is negative, zero or not finite, a box side that is
/// not positive ([`Error::Urdf`] naming the link and the element).
pub fn load_bodies(
    urdf_text: &str,
    source: &str,
    chain: &Chain,
    package_path: &[PathBuf],
    base_dir: Option<&Path>,
) -> Result<Vec<Vec<Body>>> {
    let robot = urdf_rs::read_from_string(urdf_text).map_err(|e| Error::Urdf {
        file: source.to_string(),
        element: "document".into(),
        message: format!("not a readable URDF <robot> document: {e}"),
    })?;
    let joints = chain.joints();
    let links = chain.links();
    let segs = chain.segments();
    // For each link on the path, the part it moves with and its placement in that part's frame.
    let mut out: Vec<Vec<Body>> = vec![Vec::new(); chain.dof() + 1];
    let mut part = 0;
    let mut placement = Transform::IDENTITY;
    for (i, link) in links.iter().enumerate() {
        if i > 0 {
            let ji = i - 1;
            let j = &joints[ji];
            if let Some(k) = segs.iter().position(|s| s.joint == ji) {
                part = k + 1;
                placement = Transform::IDENTITY;
            } else {
                let value = chain.locked().iter().find(|(n, _)| *n == j.name).map_or(0.0, |(_, v)| *v);
                placement = placement.then(&Transform::from_origin(&j.origin)).then(&motion(j, value));
            }
        }
        let Some(ul) = robot.links.iter().find(|l| l.name == link.name) else { continue };
        let mut bodies = Vec::new();
        for (ci, c) in ul.collision.iter().enumerate() {
            let element = match &c.name {
                Some(n) => format!("link '{}' <collision> {ci} ('{n}')", link.name),
                None => format!("link '{}' <collision> {ci}", link.name),
            };
            let err =
                |m: String| Error::Urdf { file: source.to_string(), element: element.clone(), message: m };
            let o = Origin { xyz: c.origin.xyz.0, rpy: c.origin.rpy.0 };
            if o.xyz.iter().chain(o.rpy.iter()).any(|v| !v.is_finite()) {
                return Err(err(format!("<origin> xyz {:?} rpy {:?} must be finite", o.xyz, o.rpy)));
            }
            let origin = placement.then(&Transform::from_origin(&o));
            let (shape, what) = match &c.geometry {
                urdf_rs::Geometry::Sphere { radius } => (
                    Shape::Sphere { radius: positive(*radius, "<sphere> radius").map_err(err)? },
                    "sphere".into(),
                ),
                urdf_rs::Geometry::Cylinder { radius, length } => (
                    Shape::Cylinder {
                        radius: positive(*radius, "<cylinder> radius").map_err(err)?,
                        half_length: 0.5 * positive(*length, "<cylinder> length").map_err(err)?,
                    },
                    "cylinder".into(),
                ),
                urdf_rs::Geometry::Capsule { radius, length } => (
                    Shape::Capsule {
                        radius: positive(*radius, "<capsule> radius").map_err(err)?,
                        half_length: 0.5 * non_negative(*length, "<capsule> length").map_err(err)?,
                    },
                    "capsule".into(),
                ),
                urdf_rs::Geometry::Box { size } => {
                    let mut e = [0.0; 3];
                    for (a, (v, name)) in size.0.iter().zip(["x", "y", "z"]).enumerate() {
                        e[a] = 0.5 * positive(*v, &format!("<box> size {name}")).map_err(err)?;
                    }
                    (Shape::Box { half_extents: e }, "box".into())
                }
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let scale = scale.map_or([1.0; 3], |s| s.0);
                    if scale.iter().any(|s| !(s.is_finite() && *s != 0.0)) {
                        return Err(err(format!("<mesh> scale {scale:?}: need finite non-zero factors")));
                    }
                    let path = resolve(filename, package_path, base_dir, &link.name)?;
                    let shape =
                        read_mesh(&path, scale).map_err(|m| err(format!("<mesh> {filename}: {m}")))?;
                    (shape, format!("mesh {filename}"))
                }
            };
            bodies.push(Body { link: link.name.clone(), origin, shape, source: what });
        }
        merge_capsules(&mut bodies);
        out[part].extend(bodies);
    }
    Ok(out)
}

/// Loads the bodies of `chain` from a URDF file (see [`load_bodies`]); relative mesh filenames are
/// resolved against the file's folder.
pub fn load_bodies_file(path: &Path, chain: &Chain, package_path: &[PathBuf]) -> Result<Vec<Vec<Body>>> {
    let text =
        std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.to_path_buf(), error })?;
    let label = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
    load_bodies(&text, &label, chain, package_path, path.parent())
}

/// The motion of a locked joint at `value`.
fn motion(j: &crate::model::joint::Joint, value: f64) -> Transform {
    match j.kind {
        JointKind::Fixed => Transform::IDENTITY,
        JointKind::Prismatic => {
            Transform { rot: IDENTITY, trans: [j.axis[0] * value, j.axis[1] * value, j.axis[2] * value] }
        }
        _ => Transform { rot: axis_angle(&j.axis, value), trans: [0.0; 3] },
    }
}

fn positive(v: f64, what: &str) -> std::result::Result<f64, String> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(format!("{what} = {v}: need a finite value > 0 [m]")) }
}

fn non_negative(v: f64, what: &str) -> std::result::Result<f64, String> {
    if v.is_finite() && v >= 0.0 { Ok(v) } else { Err(format!("{what} = {v}: need a finite value >= 0 [m]")) }
}

/// The file a mesh filename names, or [`Error::MeshNotFound`] with every path tried.
fn resolve(filename: &str, package_path: &[PathBuf], base_dir: Option<&Path>, link: &str) -> Result<PathBuf> {
    let tried: Vec<PathBuf> = if let Some(rest) = filename.strip_prefix("package://") {
        package_path.iter().map(|root| root.join(rest)).collect()
    } else if let Some(rest) = filename.strip_prefix("file://") {
        vec![PathBuf::from(rest)]
    } else {
        let p = Path::new(filename);
        vec![match base_dir {
            Some(b) if p.is_relative() => b.join(p),
            _ => p.to_path_buf(),
        }]
    };
    match tried.iter().find(|p| p.is_file()) {
        Some(p) => Ok(p.clone()),
        None => Err(Error::MeshNotFound { uri: filename.to_string(), link: link.to_string(), tried }),
    }
}

/// Reads an STL file and returns the convex hull of its scaled vertices.
fn read_mesh(path: &Path, scale: [f64; 3]) -> std::result::Result<Shape, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mesh = stl_io::read_stl(&mut std::io::Cursor::new(&bytes))
        .map_err(|e| format!("{} is not a readable STL file (binary or ASCII): {e}", path.display()))?;
    if mesh.faces.is_empty() || mesh.vertices.is_empty() {
        return Err(format!("{} has no triangle", path.display()));
    }
    let pts: Vec<Vector> = mesh
        .vertices
        .iter()
        .map(|v| vector([v.0[0] as f64 * scale[0], v.0[1] as f64 * scale[1], v.0[2] as f64 * scale[2]]))
        .collect();
    if pts.iter().any(|p| !p.is_finite()) {
        return Err(format!("{} has a vertex that is not finite", path.display()));
    }
    let degenerate =
        || format!("{} is degenerate (all vertices on a plane or a line): no 3-D hull", path.display());
    let (hv, ht) = parry3d_f64::transformation::try_convex_hull(&pts).map_err(|_| degenerate())?;
    let points: Vec<[f64; 3]> = hv.iter().map(|v| [v.x, v.y, v.z]).collect();
    let extent = points.iter().flat_map(|p| p.iter()).fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    let vol = hull_volume(&points, &ht);
    if ht.len() < 4 || vol.is_nan() || vol <= 1e-9 * extent.powi(3) {
        return Err(degenerate());
    }
    Ok(Shape::Mesh { points, triangles: ht })
}

/// Replaces each cylinder that has a sphere of its radius near each end centre by one capsule.
///
/// Recognised when both sphere radii equal the cylinder's `r` (to 1e-9 relative) and the sphere
/// centres `c₀, c₁` lie within `0.01·r` of the cylinder's end centres (URDFs write `rpy="1.57 …"`,
/// which moves the ends by up to 1e-4 m). The capsule is the segment `c₀c₁` with radius `r + δ`,
/// `δ` the largest distance of the cylinder's end centres to that segment, so that it contains the
/// cylinder and both spheres.
fn merge_capsules(bodies: &mut Vec<Body>) {
    let mut used = vec![false; bodies.len()];
    let mut merged = Vec::new();
    for i in 0..bodies.len() {
        let Shape::Cylinder { half_length: h, radius: r } = bodies[i].shape else { continue };
        let ends = [bodies[i].to_joint(&[0.0, 0.0, -h]), bodies[i].to_joint(&[0.0, 0.0, h])];
        let find = |end: &[f64; 3], used: &[bool]| {
            (0..bodies.len())
                .filter(|&s| {
                    !used[s]
                        && matches!(bodies[s].shape, Shape::Sphere { radius } if (radius - r).abs() <= 1e-9 * r)
                        && dist(&bodies[s].origin.trans, end) <= 0.01 * r
                })
                .min_by(|&a, &b| {
                    dist(&bodies[a].origin.trans, end).total_cmp(&dist(&bodies[b].origin.trans, end))
                })
        };
        let Some(s0) = find(&ends[0], &used) else { continue };
        used[s0] = true;
        let Some(s1) = find(&ends[1], &used) else {
            used[s0] = false;
            continue;
        };
        used[s1] = true;
        used[i] = true;
        let (c0, c1) = (bodies[s0].origin.trans, bodies[s1].origin.trans);
        let delta = ends.iter().map(|e| dist(e, &closest_on_segment(e, &c0, &c1))).fold(0.0, f64::max);
        let axis = sub(&c1, &c0);
        let len = dot(&axis, &axis).sqrt();
        let rot = if len > 0.0 {
            let z = normalize(&axis);
            let (x, y) = orthonormal(&z);
            [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
        } else {
            bodies[i].origin.rot
        };
        let source = if delta > 1e-12 {
            format!("cylinder + 2 spheres, radius + {delta:.2e} m for the spheres' offset")
        } else {
            "cylinder + 2 spheres".to_string()
        };
        merged.push(Body {
            link: bodies[i].link.clone(),
            origin: Transform { rot, trans: std::array::from_fn(|k| 0.5 * (c0[k] + c1[k])) },
            shape: Shape::Capsule { half_length: 0.5 * len, radius: r + delta },
            source,
        });
    }
    if merged.is_empty() {
        return;
    }
    let mut k = 0;
    bodies.retain(|_| {
        k += 1;
        !used[k - 1]
    });
    merged.append(bodies);
    *bodies = merged;
}

/// `(spheres, capsules)` enclosing the polytope with vertices `v` and edges `edges`, in its frame.
#[expect(clippy::type_complexity, reason = "the two lists of Enclosing, before transformation")]
fn fit_polytope(
    v: &[[f64; 3]],
    edges: &[(usize, usize)],
) -> (Vec<([f64; 3], f64)>, Vec<([f64; 3], [f64; 3], f64)>) {
    let mut best: Option<(f64, Vec<([f64; 3], [f64; 3], f64)>)> = None;
    let axes = principal_axes(v);
    for &u in &axes {
        let t: Vec<f64> = v.iter().map(|p| dot(p, &u)).collect();
        let (t0, t1) = t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        for m in 1..=MAX_PIECES {
            let cuts: Vec<f64> = (0..=m).map(|i| t0 + (t1 - t0) * i as f64 / m as f64).collect();
            let mut caps = Vec::with_capacity(m);
            for s in 0..m {
                let (lo, hi) = (cuts[s], cuts[s + 1]);
                let first = s == 0;
                let last = s + 1 == m;
                let mut pts: Vec<[f64; 3]> = v
                    .iter()
                    .zip(&t)
                    .filter(|(_, ti)| (first || **ti >= lo) && (last || **ti <= hi))
                    .map(|(p, _)| *p)
                    .collect();
                for &(a, b) in edges {
                    for (plane, needed) in [(lo, !first), (hi, !last)] {
                        let (ta, tb) = (t[a], t[b]);
                        if needed && (ta - plane) * (tb - plane) < 0.0 {
                            let f = (plane - ta) / (tb - ta);
                            pts.push(std::array::from_fn(|i| v[a][i] + f * (v[b][i] - v[a][i])));
                        }
                    }
                }
                if pts.is_empty() {
                    continue;
                }
                let mut dirs = principal_axes(&pts);
                dirs.extend(axes.iter().copied());
                let fit = dirs.iter().map(|w| fit_capsule(&pts, w)).min_by(|x, y| {
                    capsule_volume(dist(&x.0, &x.1), x.2).total_cmp(&capsule_volume(dist(&y.0, &y.1), y.2))
                });
                caps.extend(fit);
            }
            let vol: f64 = caps.iter().map(|(a, b, r)| capsule_volume(dist(a, b), *r)).sum();
            if best.as_ref().is_none_or(|(bv, _)| vol < *bv) {
                best = Some((vol, caps));
            }
        }
    }
    let caps = best.map(|(_, c)| c).unwrap_or_default();
    let mut spheres = Vec::new();
    let mut capsules = Vec::new();
    for (a, b, r) in caps {
        if dist(&a, &b) == 0.0 { spheres.push((a, r)) } else { capsules.push((a, b, r)) }
    }
    (spheres, capsules)
}

/// The shortest capsule of axis direction `u` (unit) with the smallest radius containing `pts`.
fn fit_capsule(pts: &[[f64; 3]], u: &Vec3<f64>) -> ([f64; 3], [f64; 3], f64) {
    let (e1, e2) = orthonormal(u);
    let proj: Vec<[f64; 2]> = pts.iter().map(|p| [dot(p, &e1), dot(p, &e2)]).collect();
    let (c, _) = min_circle(&proj);
    let d: Vec<f64> = proj.iter().map(|q| (q[0] - c[0]).hypot(q[1] - c[1])).collect();
    let r0 = d.iter().fold(0.0_f64, |m, &x| m.max(x));
    let scale = pts.iter().flat_map(|p| p.iter()).fold(0.0_f64, |m, x| m.max(x.abs()));
    // Rounding margin, far below the containment tolerance.
    let r = r0 * (1.0 + 1e-14) + 1e-15 * scale.max(1e-3);
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for (p, di) in pts.iter().zip(&d) {
        let ti = dot(p, u);
        let s = (r * r - di * di).max(0.0).sqrt();
        a = a.min(ti + s);
        b = b.max(ti - s);
    }
    if a > b {
        let m = 0.5 * (a + b);
        (a, b) = (m, m);
    }
    let point = |t: f64| -> [f64; 3] { std::array::from_fn(|i| c[0] * e1[i] + c[1] * e2[i] + t * u[i]) };
    (point(a), point(b), r)
}

/// The smallest circle containing `pts` (Welzl's algorithm, iterative, in a fixed pseudo-random order).
fn min_circle(pts: &[[f64; 2]]) -> ([f64; 2], f64) {
    let mut p = pts.to_vec();
    // Deterministic shuffle (a linear congruential generator): expected linear time.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    for i in (1..p.len()).rev() {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        p.swap(i, (state >> 33) as usize % (i + 1));
    }
    let inside =
        |c: &[f64; 2], r: f64, q: &[f64; 2]| (q[0] - c[0]).hypot(q[1] - c[1]) <= r * (1.0 + 1e-12) + 1e-15;
    let mid = |a: &[f64; 2], b: &[f64; 2]| {
        let c = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        (c, (a[0] - c[0]).hypot(a[1] - c[1]))
    };
    let Some(&p0) = p.first() else { return ([0.0; 2], 0.0) };
    let (mut c, mut r) = (p0, 0.0);
    for i in 0..p.len() {
        if inside(&c, r, &p[i]) {
            continue;
        }
        (c, r) = (p[i], 0.0);
        for j in 0..i {
            if inside(&c, r, &p[j]) {
                continue;
            }
            (c, r) = mid(&p[i], &p[j]);
            for k in 0..j {
                if inside(&c, r, &p[k]) {
                    continue;
                }
                (c, r) = circumcircle(&p[i], &p[j], &p[k]).unwrap_or_else(|| {
                    // Collinear: the circle on the two farthest apart.
                    let cands = [mid(&p[i], &p[j]), mid(&p[i], &p[k]), mid(&p[j], &p[k])];
                    cands.into_iter().fold(cands[0], |m, x| if x.1 > m.1 { x } else { m })
                });
            }
        }
    }
    (c, r)
}

fn circumcircle(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]) -> Option<([f64; 2], f64)> {
    let (bx, by) = (b[0] - a[0], b[1] - a[1]);
    let (cx, cy) = (c[0] - a[0], c[1] - a[1]);
    let d = 2.0 * (bx * cy - by * cx);
    let scale = (bx * bx + by * by).max(cx * cx + cy * cy);
    if d.abs() <= 1e-14 * scale || scale == 0.0 {
        return None;
    }
    let b2 = bx * bx + by * by;
    let c2 = cx * cx + cy * cy;
    let ux = (cy * b2 - by * c2) / d;
    let uy = (bx * c2 - cx * b2) / d;
    Some(([a[0] + ux, a[1] + uy], ux.hypot(uy)))
}

/// The eigenvectors of the covariance of `v` (principal axes), unit length.
fn principal_axes(v: &[[f64; 3]]) -> Vec<Vec3<f64>> {
    let n = v.len().max(1) as f64;
    let mean: [f64; 3] = std::array::from_fn(|i| v.iter().map(|p| p[i]).sum::<f64>() / n);
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for p in v {
        let d = nalgebra::Vector3::new(p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]);
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut axes: Vec<Vec3<f64>> = (0..3)
        .map(|k| {
            let c = eig.eigenvectors.column(k);
            let norm = c.norm();
            if norm > 0.0 && norm.is_finite() { [c[0] / norm, c[1] / norm, c[2] / norm] } else { [0.0; 3] }
        })
        .filter(|a| a.iter().any(|x| *x != 0.0))
        .collect();
    for e in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        axes.push(e);
    }
    axes
}

fn orthonormal(u: &Vec3<f64>) -> (Vec3<f64>, Vec3<f64>) {
    let a = if u[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let e1 = normalize(&cross(u, &a));
    let e2 = cross(u, &e1);
    (e1, e2)
}

fn box_corners(e: &[f64; 3]) -> [[f64; 3]; 8] {
    std::array::from_fn(|i| {
        let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
        [s(0) * e[0], s(1) * e[1], s(2) * e[2]]
    })
}

fn box_edges() -> Vec<(usize, usize)> {
    (0..8usize).flat_map(|i| (0..3).map(move |b| (i, i ^ (1 << b)))).filter(|(a, b)| a < b).collect()
}

fn capsule_volume(length: f64, r: f64) -> f64 {
    use std::f64::consts::PI;
    PI * r * r * length + 4.0 / 3.0 * PI * r * r * r
}

/// Volume of a closed outward-oriented triangle mesh (divergence theorem about the first vertex).
fn hull_volume(points: &[[f64; 3]], triangles: &[[u32; 3]]) -> f64 {
    let Some(o) = points.first() else { return 0.0 };
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| sub(&points[i as usize], o));
            dot(&a, &cross(&b, &c)) / 6.0
        })
        .sum()
}

fn closest_on_segment(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let l2 = dot(&ab, &ab);
    let s = if l2 > 0.0 { (dot(&sub(p, a), &ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    std::array::from_fn(|i| a[i] + s * ab[i])
}

fn apply(t: &Transform, p: &[f64; 3]) -> [f64; 3] {
    let q = mat_vec(&t.rot, p);
    [q[0] + t.trans[0], q[1] + t.trans[1], q[2] + t.trans[2]]
}

fn vector(p: [f64; 3]) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn normalize(a: &[f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(&d, &d).sqrt()
}

/// A number in short form (`0.09`, `0.283`).
fn short(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_circle_of_square_corners_is_the_circumcircle() {
        let (c, r) = min_circle(&[[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0], [0.2, 0.1]]);
        approx::assert_abs_diff_eq!(c[0], 0.0, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(c[1], 0.0, epsilon = 1e-12);
        approx::assert_relative_eq!(r, 2f64.sqrt(), epsilon = 1e-12);
    }

    #[test]
    fn box_enclosing_contains_its_corners() {
        let body = Body {
            link: "l".into(),
            origin: Transform::IDENTITY,
            shape: Shape::Box { half_extents: [0.3, 0.05, 0.1] },
            source: "box".into(),
        };
        let enc = body.enclosing().unwrap();
        assert!(enc.volume_ratio() >= 1.0 && enc.volume_ratio() < 3.0, "{}", enc.describe());
    }
}
