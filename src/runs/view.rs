//! The 3-D view of a run: one self-contained HTML page (`view.html`) that opens from the file system
//! without network. three.js (the npm package `three`, version [`THREE_VERSION`], MIT licence,
//! vendored unmodified under `assets/three/`) and the page's own script are inline; the run is a JSON
//! document ([`ViewData`]) inside the page.
//!
//! The page shows the arm's bodies ([`ViewLink`]: the capsules of the segment model, or the URDF
//! collision bodies when the scene uses them; [`view_links`]), each link coloured by its exact
//! clearance to the obstacles and, when self-collision is checked, to the arm's other bodies
//! (whichever is nearer contact on its scale), the obstacles as their true shapes and the boundaries `h = 0` of
//! their constraints (superquadric meshes, translucent), the desired path and the traced tip path,
//! animated over the run's time (play/pause, a time slider, the speed), and a small clearance plot
//! with a cursor. Planar runs are seen from above. `view.html#t=1.5` opens paused at `t = 1.5 s`,
//! `#t=end` at the end (for screenshots); `#t=…&speed=2` also sets the speed.
//!
//! # Frames and units
//!
//! Metres, seconds, the base frame (the chain's root link, `z` up). A pose is 12 numbers: the
//! rotation rows first (`r00 r01 r02 r10 … r22`, columns = the local axes in the base frame), then the
//! translation: `x_base = R·x_local + t`. Chain frames are [`crate::kinematics::forward`]'s:
//! `frames[k]` is actuated joint `k`'s moving frame, `frames[n]` the tip.
//!
//! # The document
//!
//! * `times` — the drawn sample times (at most [`MAX_FRAMES`], evenly strided, always the last);
//! * `frames[i][f]` — the pose of chain frame `f` at `times[i]`;
//! * `links[l]` — `name`, `bodies` (each fixed in a chain frame, see [`ViewBody`]) and
//!   `clearance[i]` (the link's smallest exact clearance to the obstacles at `times[i]`, `null` when
//!   not measured), `self_clearance[i]` (its smallest exact distance to the bodies it is checked
//!   against, `null` without self-collision pairs);
//! * `obstacles[o]` — `name`, `surfaces` (meshes in the obstacle frame: `role` `true` for the true
//!   shape, `shape` for the superquadric when no true shape is known, `constraint` for a boundary
//!   `h = 0`), `poses` (one per time, or one when it does not move) and `constraint_poses` (where
//!   the constraints see the obstacle, e.g. a sensor's reports; absent when the same);
//! * `desired` / `traced` — the desired and reached tip positions at `times`;
//! * `clearance`, `self_clearance` — the run's exact clearance to the obstacles and between the arm's
//!   own bodies at `times` (`null` when not measured), `margin` the largest clearance the obstacle
//!   constraints promise and `self_margin` the self-collision margin (the colour scales: red at
//!   contact, green at three times the margin; 0.2 m and 0.05 m when there is none).

use serde::Serialize;

use crate::avoidance::arm::{Anchor, ArmGeometry, BodyKind};
use crate::avoidance::clearance::bodies::placed_signed_distance;
use crate::avoidance::clearance::{ExactShape, PLANAR_HALF_HEIGHT, Placement, TrueShape};
use crate::avoidance::obstacle::motion::Pose;
use crate::avoidance::obstacle::superquadric::Superquadric;
use crate::avoidance::scene::{Scene, SceneObstacle};
use crate::control::tracker::Trajectory;
use crate::error::{Error, Result};
use crate::inverse::task::Task;
use crate::kinematics::forward::{Frame, forward};
use crate::model::bodies::Shape;
use crate::model::chain::{Chain, Transform};

/// The version of the vendored three.js.
pub const THREE_VERSION: &str = "0.185.1";

/// The largest number of drawn times.
pub const MAX_FRAMES: usize = 600;

/// Half-thickness \[m\] of the slabs that stand for planar obstacles (prisms along z) in the view.
const SLAB: f64 = 0.01;

const THREE_CORE: &str = include_str!("../../assets/three/three.core.min.js");
const THREE_MODULE: &str = include_str!("../../assets/three/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../../assets/three/OrbitControls.js");
const THREE_LICENSE: &str = include_str!("../../assets/three/LICENSE");
const PAGE: &str = include_str!("../../assets/view/view.html");
const APP: &str = include_str!("../../assets/view/app.js");

/// A point fixed in a chain frame (`None`: the base frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Anchored {
    /// The chain frame it moves with (`frames[f]`), or `None` for the base.
    pub frame: Option<usize>,
    /// Its coordinates in that frame \[m\].
    pub xyz: [f64; 3],
}

/// One body of the arm, as the view draws it. Every body except the capsule is fixed in `frame`
/// (`None`: the base) and placed there by `pose` (shape frame → chain frame, 12 numbers); a capsule's
/// two ends may move with different frames (the segment model's link `k` runs from `frames[k]`'s
/// origin to `frames[k + 1]`'s).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ViewBody {
    /// A ball.
    Sphere {
        /// Its centre.
        center: Anchored,
        /// Radius \[m\].
        radius: f64,
    },
    /// The segment `a`–`b` dilated by `radius`.
    Capsule {
        /// First end.
        a: Anchored,
        /// Second end.
        b: Anchored,
        /// Radius \[m\].
        radius: f64,
    },
    /// A cylinder along its local z, from `−half_length` to `half_length`.
    Cylinder {
        /// Frame it is fixed in.
        frame: Option<usize>,
        /// Shape frame → chain frame.
        pose: [f64; 12],
        /// Half length \[m\].
        half_length: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// A box `|x_i| ≤ half_extents[i]` of its local frame.
    Box {
        /// Frame it is fixed in.
        frame: Option<usize>,
        /// Shape frame → chain frame.
        pose: [f64; 12],
        /// Half side lengths \[m\].
        half_extents: [f64; 3],
    },
    /// A triangle mesh (e.g. a mesh's convex hull).
    Mesh {
        /// Frame it is fixed in.
        frame: Option<usize>,
        /// Shape frame → chain frame.
        pose: [f64; 12],
        /// Vertices \[m\], local.
        vertices: Vec<[f64; 3]>,
        /// Triangles (indices into `vertices`).
        faces: Vec<[u32; 3]>,
    },
}

/// A link and the bodies it is drawn with, coloured together by its clearance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewLink {
    /// The link's name (URDF link names joined by `+`, or `link<k>`).
    pub name: String,
    /// Its bodies.
    pub bodies: Vec<ViewBody>,
    /// Indices of the bodies of the scene's [`ArmGeometry`] that make up this link (their smallest
    /// clearance colours it); empty when the link is drawn only.
    #[serde(skip)]
    pub geometry_bodies: Vec<usize>,
    /// Smallest exact clearance \[m\] to the obstacles at each drawn time (filled by [`view_data`]).
    pub clearance: Vec<Option<f64>>,
    /// Smallest exact distance \[m\] to the arm's bodies this link is checked against (self-collision
    /// pairs) at each drawn time (filled by [`view_data`]; `None` when no pair involves the link).
    pub self_clearance: Vec<Option<f64>>,
}

/// One obstacle surface: a mesh in the obstacle frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Surface {
    /// `true` (the true shape), `shape` (the superquadric when no true shape is known) or
    /// `constraint` (a constraint boundary `h = 0`).
    pub role: &'static str,
    /// What it is, for the legend (e.g. `constraint boundary, promises 0.100 m`).
    pub label: String,
    /// Vertices \[m\].
    pub vertices: Vec<[f64; 3]>,
    /// Triangles.
    pub faces: Vec<[u32; 3]>,
}

/// One obstacle of the view.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewObstacle {
    /// Name.
    pub name: String,
    /// Its surfaces.
    pub surfaces: Vec<Surface>,
    /// Its true pose at each drawn time (one entry when it does not move).
    pub poses: Vec<[f64; 12]>,
    /// Its pose as the constraints see it, when that differs from `poses` (a sensed obstacle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub constraint_poses: Option<Vec<[f64; 12]>>,
}

/// The document inside `view.html` (see the [module documentation](self)).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewData {
    /// Title (`scenario/variant`).
    pub title: String,
    /// Whether the run is planar (seen from above).
    pub planar: bool,
    /// The run's duration \[s\].
    pub duration: f64,
    /// Drawn times \[s\].
    pub times: Vec<f64>,
    /// Chain frame poses per drawn time.
    pub frames: Vec<Vec<[f64; 12]>>,
    /// The arm's links.
    pub links: Vec<ViewLink>,
    /// The obstacles.
    pub obstacles: Vec<ViewObstacle>,
    /// Desired tip positions \[m\] at the drawn times.
    pub desired: Vec<[f64; 3]>,
    /// Reached tip positions \[m\] at the drawn times.
    pub traced: Vec<[f64; 3]>,
    /// The run's exact clearance \[m\] to the obstacles at the drawn times.
    pub clearance: Vec<Option<f64>>,
    /// The run's exact self-clearance \[m\] (between the arm's own checked bodies) at the drawn times.
    pub self_clearance: Vec<Option<f64>>,
    /// The largest clearance the constraints promise \[m\] (0 without constraints).
    pub margin: f64,
    /// The self-collision margin \[m\] (0 without self-collision).
    pub self_margin: f64,
    /// The version of three.js the page embeds.
    pub three: &'static str,
}

/// The links of an arm body model, each with the bodies the exact clearance is measured on: the
/// segment model's capsules, or the URDF collision bodies (a mesh as its hull). This is the data
/// path for any list of bodies: build [`ViewLink`]s from them and pass them to [`view_data`].
pub fn view_links(geometry: &ArmGeometry) -> Vec<ViewLink> {
    let mut links: Vec<ViewLink> = vec![];
    for (i, body) in geometry.bodies().iter().enumerate() {
        let frame = body.part.checked_sub(1);
        let drawn = match &body.kind {
            BodyKind::Capsule(c) => {
                let cap = &geometry.capsules()[*c];
                let (a, b) = match cap.anchor {
                    Anchor::Segment(k) => (
                        Anchored { frame: Some(k), xyz: [0.0; 3] },
                        Anchored { frame: Some(k + 1), xyz: [0.0; 3] },
                    ),
                    Anchor::Attached { frame, a, b } => {
                        (Anchored { frame: Some(frame), xyz: a }, Anchored { frame: Some(frame), xyz: b })
                    }
                    Anchor::Fixed { a, b } => {
                        (Anchored { frame: None, xyz: a }, Anchored { frame: None, xyz: b })
                    }
                };
                ViewBody::Capsule { a, b, radius: cap.radius }
            }
            BodyKind::Shape { shape, origin } => shape_body(shape, origin, frame),
        };
        match links.iter_mut().find(|l| l.name == body.link) {
            Some(l) => {
                l.bodies.push(drawn);
                l.geometry_bodies.push(i);
            }
            None => links.push(ViewLink {
                name: body.link.clone(),
                bodies: vec![drawn],
                geometry_bodies: vec![i],
                clearance: vec![],
                self_clearance: vec![],
            }),
        }
    }
    links
}

/// A collision shape placed by `origin` in `frame`.
fn shape_body(shape: &Shape, origin: &Transform, frame: Option<usize>) -> ViewBody {
    let at = |x: [f64; 3]| Anchored { frame, xyz: apply(origin, &x) };
    let pose = transform12(origin);
    match shape {
        Shape::Sphere { radius } => ViewBody::Sphere { center: at([0.0; 3]), radius: *radius },
        Shape::Capsule { half_length, radius } => ViewBody::Capsule {
            a: at([0.0, 0.0, -half_length]),
            b: at([0.0, 0.0, *half_length]),
            radius: *radius,
        },
        Shape::Cylinder { half_length, radius } => {
            ViewBody::Cylinder { frame, pose, half_length: *half_length, radius: *radius }
        }
        Shape::Box { half_extents } => ViewBody::Box { frame, pose, half_extents: *half_extents },
        Shape::Mesh { points, triangles } => {
            ViewBody::Mesh { frame, pose, vertices: points.clone(), faces: triangles.clone() }
        }
    }
}

/// The drawn sample indices: every `stride`-th of `0..=k_end` and `k_end`.
fn drawn_samples(k_end: usize) -> Vec<usize> {
    let stride = (k_end + 1).div_ceil(MAX_FRAMES).max(1);
    let mut ks: Vec<usize> = (0..=k_end).step_by(stride).collect();
    if ks.last() != Some(&k_end) {
        ks.push(k_end);
    }
    ks
}

/// The self-collision pairs a view measures: body pairs of the scene's [`ArmGeometry`] (e.g.
/// [`crate::avoidance::self_collision::SelfClearanceMonitor::pairs`]) and the self-collision margin
/// \[m\] (its colour scale).
#[derive(Debug, Clone, Copy)]
pub struct SelfPairs<'a> {
    /// Checked body pairs (indices into the geometry's bodies).
    pub pairs: &'a [(usize, usize)],
    /// Security margin d_s \[m\].
    pub margin: f64,
}

/// The view's document for a run: `links` are the bodies to draw (usually [`view_links`] of the
/// scene's geometry); their clearances are measured here, exactly, against the obstacles' true
/// shapes at their true poses and, with `self_pairs`, between the pairs' bodies.
pub fn view_data(
    title: &str,
    chain: &Chain,
    task: Task,
    scene: &Scene,
    traj: &Trajectory,
    mut links: Vec<ViewLink>,
    self_pairs: Option<SelfPairs<'_>>,
) -> Result<ViewData> {
    let n = chain.dof();
    if traj.n != n || traj.samples.is_empty() {
        return Err(Error::parameter(
            "view trajectory",
            format!("{} joints, {} samples", traj.n, traj.samples.len()),
            format!("a trajectory of the {n}-joint chain with at least one sample"),
        ));
    }
    let planar = task == Task::Planar;
    let ks = drawn_samples(traj.solved());
    let times: Vec<f64> = ks.iter().map(|&k| traj.samples[k].t).collect();
    let mut buf = vec![Frame::<f64>::default(); n + 1];
    let mut frames = Vec::with_capacity(ks.len());
    let exact: Vec<Option<ExactShape>> =
        scene.obstacles().iter().map(|o| o.exact.as_ref().and_then(|e| ExactShape::new(e).ok())).collect();
    let geometry = scene.geometry();
    for l in &mut links {
        l.clearance = Vec::with_capacity(ks.len());
        l.self_clearance = Vec::with_capacity(ks.len());
    }
    // The link drawing each geometry body, for the self-collision pairs.
    let mut link_of = vec![None; geometry.bodies().len()];
    for (li, l) in links.iter().enumerate() {
        for &b in &l.geometry_bodies {
            if let Some(slot) = link_of.get_mut(b) {
                *slot = Some(li);
            }
        }
    }
    let pairs = self_pairs.map_or(&[][..], |s| s.pairs);
    let mut nearest: Vec<Option<f64>> = vec![None; links.len()];
    for (&k, &t) in ks.iter().zip(&times) {
        forward(chain, traj.q(k), &mut buf);
        frames.push(buf.iter().map(frame12).collect());
        let placements: Vec<Option<(Placement, &ExactShape)>> = scene
            .obstacles()
            .iter()
            .zip(&exact)
            .map(|(o, e)| {
                let p = o.truth.pose(t);
                e.as_ref().map(|e| (Placement { rotation: p.rotation, translation: p.translation }, e))
            })
            .collect();
        for l in &mut links {
            let mut best: Option<f64> = None;
            for &b in &l.geometry_bodies {
                if b >= geometry.bodies().len() {
                    continue;
                }
                let placed = geometry.placed(b, &buf);
                for (placement, shape) in placements.iter().flatten() {
                    let d = shape.placed_signed_distance(placement, &placed);
                    best = Some(best.map_or(d, |m| m.min(d)));
                }
            }
            l.clearance.push(best.map(round));
        }
        nearest.fill(None);
        for &(x, y) in pairs {
            if x >= link_of.len() || y >= link_of.len() {
                continue;
            }
            let d = placed_signed_distance(&geometry.placed(x, &buf), &geometry.placed(y, &buf));
            for li in [link_of[x], link_of[y]].into_iter().flatten() {
                nearest[li] = Some(nearest[li].map_or(d, |m: f64| m.min(d)));
            }
        }
        for (l, d) in links.iter_mut().zip(&nearest) {
            l.self_clearance.push(d.map(round));
        }
    }
    let obstacles =
        scene.obstacles().iter().map(|o| view_obstacle(o, &times, planar)).collect::<Result<Vec<_>>>()?;
    let m = traj.m;
    let point = |v: &[f64], k: usize| -> [f64; 3] {
        let p = &v[k * m..k * m + m.min(3)];
        [round(p[0]), round(p[1]), if p.len() > 2 { round(p[2]) } else { 0.0 }]
    };
    let margin = scene
        .obstacles()
        .iter()
        .flat_map(|o| o.constraints().iter().map(|(_, c)| c.promised_clearance()))
        .fold(0.0, f64::max);
    Ok(ViewData {
        title: title.into(),
        planar,
        duration: traj.samples.last().map_or(0.0, |s| s.t),
        desired: ks.iter().map(|&k| point(&traj.xd, k)).collect(),
        traced: ks.iter().map(|&k| point(&traj.x, k)).collect(),
        clearance: ks.iter().map(|&k| traj.samples[k].observation.clearance.map(round)).collect(),
        self_clearance: ks.iter().map(|&k| traj.samples[k].observation.self_clearance.map(round)).collect(),
        times,
        frames,
        links,
        obstacles,
        margin,
        self_margin: self_pairs.map_or(0.0, |s| s.margin),
        three: THREE_VERSION,
    })
}

/// An obstacle's surfaces and poses.
fn view_obstacle(o: &SceneObstacle, times: &[f64], planar: bool) -> Result<ViewObstacle> {
    let mut surfaces = vec![];
    match &o.exact {
        Some(e) => surfaces.push(true_surface(e, planar)?),
        None => surfaces.push(Surface {
            role: "shape",
            label: format!("{} (superquadric {})", o.name, o.shape.kind()),
            ..level_surface(&o.shape, 0.0)
        }),
    }
    let mut seen: Vec<(Superquadric, f64)> = vec![];
    for (_, c) in o.constraints() {
        let (shape, level) = c.boundary();
        if seen.contains(&(shape, level)) {
            continue;
        }
        seen.push((shape, level));
        surfaces.push(Surface {
            role: "constraint",
            label: format!("constraint boundary h = 0, promises {:.3} m", c.promised_clearance()),
            ..level_surface(&shape, level)
        });
    }
    let poses = poses(times, |t| o.truth.pose(t));
    let seen_poses = poses_all(times, |t| o.motion.pose(t));
    let constraint_poses = (seen_poses != poses_all(times, |t| o.truth.pose(t))).then(|| compact(seen_poses));
    Ok(ViewObstacle { name: o.name.clone(), surfaces, poses, constraint_poses })
}

fn poses_all(times: &[f64], f: impl Fn(f64) -> Pose) -> Vec<[f64; 12]> {
    times.iter().map(|&t| pose12(&f(t))).collect()
}

/// The poses at `times`, one entry when they are all the same.
fn poses(times: &[f64], f: impl Fn(f64) -> Pose) -> Vec<[f64; 12]> {
    compact(poses_all(times, f))
}

fn compact(all: Vec<[f64; 12]>) -> Vec<[f64; 12]> {
    if all.windows(2).all(|w| w[0] == w[1]) { all.into_iter().take(1).collect() } else { all }
}

/// A true shape's mesh (planar prisms as thin slabs).
fn true_surface(shape: &TrueShape, planar: bool) -> Result<Surface> {
    let slab = |h: f64| if planar && h >= PLANAR_HALF_HEIGHT { SLAB } else { h };
    let (vertices, faces) = match shape {
        TrueShape::Ball { radius } => {
            let r = *radius;
            star_mesh(|u| [r * u[0], r * u[1], r * u[2]])
        }
        TrueShape::Cuboid { half_extents: h } => box_mesh([h[0], h[1], slab(h[2])]),
        TrueShape::Cylinder { radius, half_height } => {
            let r = *radius;
            prism_mesh(&scaled_circle(64, r), slab(*half_height), 1.0)
        }
        TrueShape::Cone { radius, half_height } => {
            let r = *radius;
            prism_mesh(&scaled_circle(64, r), *half_height, 0.0)
        }
        TrueShape::ConvexPolyhedron { .. } => shape.hull().ok_or_else(|| {
            Error::parameter("view: polyhedron", "degenerate points", "points spanning a solid")
        })?,
    };
    let label = match shape {
        TrueShape::Ball { radius } => format!("ball r = {radius} m"),
        TrueShape::Cuboid { half_extents: h } if h[2] >= PLANAR_HALF_HEIGHT => {
            format!("rectangle {} × {} m", 2.0 * h[0], 2.0 * h[1])
        }
        TrueShape::Cuboid { half_extents: h } => {
            format!("box {} × {} × {} m", 2.0 * h[0], 2.0 * h[1], 2.0 * h[2])
        }
        TrueShape::Cylinder { radius, half_height } if *half_height >= PLANAR_HALF_HEIGHT => {
            format!("disc r = {radius} m")
        }
        TrueShape::Cylinder { radius, half_height } => {
            format!("cylinder r = {radius} m, h = {} m", 2.0 * half_height)
        }
        TrueShape::Cone { radius, half_height } => {
            format!("cone r = {radius} m, h = {} m", 2.0 * half_height)
        }
        TrueShape::ConvexPolyhedron { points } => format!("convex hull of {} points", points.len()),
    };
    Ok(Surface { role: "true", label: format!("true shape: {label}"), vertices: round3(vertices), faces })
}

/// The surface `S(x) = level` of a superquadric, star-shaped about its centre: along each direction
/// the radius where `S` crosses `level` (bisection). Planar forms (prisms along z) become slabs.
fn level_surface(shape: &Superquadric, level: f64) -> Surface {
    let radius = |u: [f64; 3]| -> f64 {
        let outside = |rho: f64| shape.value(&[u[0] * rho, u[1] * rho, u[2] * rho]) > level;
        let (mut lo, mut hi) = (0.0, 1e-3);
        while !outside(hi) && hi < 1e3 {
            hi *= 2.0;
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if outside(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (vertices, faces) = if shape.is_planar() {
        let outline: Vec<[f64; 2]> = circle(96)
            .iter()
            .map(|p| {
                let r = radius([p[0], p[1], 0.0]);
                [r * p[0], r * p[1]]
            })
            .collect();
        prism_mesh(&outline, SLAB, 1.0)
    } else {
        star_mesh(|u| {
            let r = radius(u);
            [r * u[0], r * u[1], r * u[2]]
        })
    };
    Surface { role: "constraint", label: String::new(), vertices: round3(vertices), faces }
}

/// `n` unit vectors around the circle.
fn circle(n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            [a.cos(), a.sin()]
        })
        .collect()
}

/// `n` points on the circle of radius `r`.
fn scaled_circle(n: usize, r: f64) -> Vec<[f64; 2]> {
    circle(n).into_iter().map(|p| [r * p[0], r * p[1]]).collect()
}

/// A closed latitude-longitude mesh through `point(u)` for unit directions `u`: the two poles and
/// `LAT − 1` rings of `LON` vertices.
fn star_mesh(point: impl Fn([f64; 3]) -> [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    const LAT: usize = 24;
    const LON: usize = 48;
    let mut v = vec![point([0.0, 0.0, 1.0])];
    for i in 1..LAT {
        let th = i as f64 / LAT as f64 * std::f64::consts::PI;
        for j in 0..LON {
            let ph = j as f64 / LON as f64 * std::f64::consts::TAU;
            v.push(point([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]));
        }
    }
    v.push(point([0.0, 0.0, -1.0]));
    let (north, south) = (0u32, (v.len() - 1) as u32);
    // Ring i (1 … LAT − 1), longitude j.
    let id = |i: usize, j: usize| (1 + (i - 1) * LON + j % LON) as u32;
    let mut f = vec![];
    for j in 0..LON {
        f.push([north, id(1, j), id(1, j + 1)]);
        f.push([south, id(LAT - 1, j + 1), id(LAT - 1, j)]);
    }
    for i in 1..LAT - 1 {
        for j in 0..LON {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (v, f)
}

/// A prism (or a cone when `top = 0`) over a closed outline, from `z = −h` to `z = h`; the top
/// outline is the bottom one scaled by `top`.
fn prism_mesh(outline: &[[f64; 2]], h: f64, top: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let n = outline.len();
    let mut v: Vec<[f64; 3]> = outline.iter().map(|p| [p[0], p[1], -h]).collect();
    v.extend(outline.iter().map(|p| [top * p[0], top * p[1], h]));
    v.push([0.0, 0.0, -h]);
    v.push([0.0, 0.0, h]);
    let (cb, ct) = ((2 * n) as u32, (2 * n + 1) as u32);
    let mut f = vec![];
    for i in 0..n {
        let j = (i + 1) % n;
        let (a, b, c, d) = (i as u32, j as u32, (n + i) as u32, (n + j) as u32);
        f.push([a, b, d]);
        f.push([a, d, c]);
        f.push([cb, b, a]);
        f.push([ct, c, d]);
    }
    (v, f)
}

/// A box with half extents `h`.
fn box_mesh(h: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let v: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
            [s(0) * h[0], s(1) * h[1], s(2) * h[2]]
        })
        .collect();
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let f = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    (v, f)
}

/// Rounds to 1e-6 (µm, µrad): the view needs no more and the page stays small.
fn round(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

fn round3(v: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
    v.into_iter().map(|p| p.map(round)).collect()
}

fn frame12(f: &Frame<f64>) -> [f64; 12] {
    let r = &f.r;
    [r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2], f.p[0], f.p[1], f.p[2]]
        .map(round)
}

fn pose12(p: &Pose) -> [f64; 12] {
    frame12(&Frame { r: p.rotation, p: p.translation })
}

fn transform12(t: &Transform) -> [f64; 12] {
    frame12(&Frame { r: t.rot, p: t.trans })
}

fn apply(t: &Transform, x: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| t.rot[i][k] * x[k]).sum::<f64>() + t.trans[i])
}

/// The page for a document: three.js, the page's script and the JSON, inline.
///
/// The JSON is written with `<`, `>` and `&` escaped (`\u003c`…), so that no text inside can close
/// its `<script>` element.
pub fn html(data: &ViewData) -> Result<String> {
    let json = serde_json::to_string(data)
        .map_err(|e| Error::parameter("view data", e, "a document serde_json can write"))?
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026");
    let title = data.title.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let license = THREE_LICENSE.replace("--", "- -");
    // One pass over the template's `{{KEY}}` markers: inserted texts are never scanned again.
    let mut out =
        String::with_capacity(PAGE.len() + THREE_CORE.len() + THREE_MODULE.len() + json.len() + 65536);
    let mut rest = PAGE;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let Some(j) = rest[i..].find("}}") else { break };
        let value = match &rest[i + 2..i + j] {
            "TITLE" => title.as_str(),
            "THREE_VERSION" => THREE_VERSION,
            "THREE_LICENSE" => license.as_str(),
            "DATA" => json.as_str(),
            "APP" => APP,
            "THREE_CORE" => THREE_CORE,
            "THREE_MODULE" => THREE_MODULE,
            "ORBIT_CONTROLS" => ORBIT_CONTROLS,
            other => {
                return Err(Error::parameter("view template marker", other, "a known marker"));
            }
        };
        out.push_str(value);
        rest = &rest[i + j + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

/// `view.html` of a run: [`view_data`] with the scene's own bodies ([`view_links`]), then [`html`].
pub fn view_html(
    title: &str,
    chain: &Chain,
    task: Task,
    scene: &Scene,
    traj: &Trajectory,
    self_pairs: Option<SelfPairs<'_>>,
) -> Result<String> {
    let data = view_data(title, chain, task, scene, traj, view_links(scene.geometry()), self_pairs)?;
    html(&data)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inline scripts cannot be closed early: none of the embedded texts holds `</script` or
    /// `<!--` (which would change how the HTML parser reads a script element).
    #[test]
    fn embedded_scripts_cannot_close_their_elements() {
        for (name, text) in [
            ("three.core", THREE_CORE),
            ("three.module", THREE_MODULE),
            ("orbit", ORBIT_CONTROLS),
            ("app", APP),
        ] {
            let lower = text.to_ascii_lowercase();
            assert!(!lower.contains("</script") && !lower.contains("<!--"), "{name}");
        }
    }

    /// The drawn samples stride evenly, include both ends and never exceed the cap.
    #[test]
    fn drawn_samples_cover_the_run() {
        for k_end in [0, 1, 599, 600, 601, 1234, 15000] {
            let ks = drawn_samples(k_end);
            assert_eq!(ks[0], 0);
            assert_eq!(*ks.last().unwrap(), k_end);
            assert!(ks.len() <= MAX_FRAMES + 1, "{k_end}: {}", ks.len());
            assert!(ks.windows(2).all(|w| w[1] > w[0]));
        }
    }

    /// Every surface mesh is closed: each edge is shared by exactly two triangles (so the translucent
    /// surfaces have no holes), and every index is in range.
    #[test]
    fn surface_meshes_are_closed() {
        let meshes = [
            star_mesh(|u| u),
            prism_mesh(&circle(12), 0.5, 1.0),
            prism_mesh(&circle(12), 0.5, 0.0),
            box_mesh([0.1, 0.2, 0.3]),
        ];
        for (m, (v, f)) in meshes.iter().enumerate() {
            let mut edges = std::collections::HashMap::new();
            for t in f {
                assert!(t.iter().all(|&i| (i as usize) < v.len()), "mesh {m}");
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                }
            }
            assert!(edges.values().all(|&c| c == 2), "mesh {m}");
        }
    }

    /// The level surface of a superquadric lies on it: `S(x) = level` at every vertex (to the
    /// bisection's precision and the rounding to 1e-6 m).
    #[test]
    fn level_surfaces_lie_on_the_superquadric() {
        let shapes = [
            (Superquadric::Ellipsoid { a: 0.3, b: 0.2, c: 0.1 }, 0.0),
            (Superquadric::Even { a: 0.3, b: 0.2, c: 0.4, n: 2 }, 0.5),
            (Superquadric::Sphere { r: 0.2 }, 0.25),
        ];
        for (shape, level) in shapes {
            let s = level_surface(&shape, level);
            for v in &s.vertices {
                let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let out = [v[0] * (1.0 + 1e-4 / r), v[1] * (1.0 + 1e-4 / r), v[2] * (1.0 + 1e-4 / r)];
                let inn = [v[0] * (1.0 - 1e-4 / r), v[1] * (1.0 - 1e-4 / r), v[2] * (1.0 - 1e-4 / r)];
                assert!(shape.value(&out) > level && shape.value(&inn) < level, "{shape:?} at {v:?}");
            }
        }
    }
}
