//! The obstacles of a scenario: their surface functions and constraints (differentiated), their true
//! shapes (checked exactly with parry, never differentiated) and their motion.
//!
//! Frames: obstacle poses place the obstacle frame in the base frame; the arm's link capsules run
//! between consecutive joint origins with radius `r_b,k` \[m\]. Clearance is the exact minimum distance
//! between the capsules and the true shapes \[m\], negative when they penetrate.

use std::sync::Arc;

use serde::Deserialize;

use crate::avoidance::arm::{ArmCapsule, ArmGeometry};
use crate::avoidance::clearance::{ExactShape, Placement, TrueShape};
use crate::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use crate::avoidance::monitor::{Monitor, Observation};
use crate::avoidance::obstacle::motion::{Motion, MotionSpec, Pose, PoseParams, Static};
use crate::avoidance::obstacle::superquadric::Superquadric;
use crate::avoidance::penalty::Penalty;
use crate::error::{Error, Result};
use crate::inverse::objective::DynTerm;
use crate::kinematics::forward::Frame;
use crate::model::chain::Chain;

/// An obstacle as a scenario file states it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// A name for reports.
    pub name: Option<String>,
    /// The surface function the constraints use (true size; margins are added by the constraints).
    pub shape: Superquadric,
    /// The true shape for exact clearance (default: derived from `shape` where it has an exact
    /// counterpart: circle, sphere, super-ellipse → rectangle, even superquadric → cuboid, cylindrical →
    /// cylinder).
    pub exact: Option<ExactSpec>,
    /// Static pose (default: the base frame).
    pub pose: Option<PoseParams>,
    /// Motion over time (overrides `pose`).
    pub motion: Option<MotionSpec>,
    /// The constraints this obstacle imposes on the arm.
    #[serde(default)]
    pub constraints: Vec<ConstraintSpec>,
}

/// A true shape as a scenario file states it.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ExactSpec {
    /// Ball of radius `radius` \[m\].
    Ball {
        /// Radius \[m\].
        radius: f64,
    },
    /// Planar disc (arm in z = 0).
    Circle {
        /// Radius \[m\].
        radius: f64,
    },
    /// Planar rectangle with half sides \[m\].
    Rectangle {
        /// Half side along x \[m\].
        half_x: f64,
        /// Half side along y \[m\].
        half_y: f64,
    },
    /// Box with half extents \[m\].
    Cuboid {
        /// Half extents \[m\].
        half_extents: [f64; 3],
    },
    /// Cylinder along local z.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Half height \[m\].
        half_height: f64,
    },
    /// Cone along local z, apex at +z.
    Cone {
        /// Base radius \[m\].
        radius: f64,
        /// Half height \[m\].
        half_height: f64,
    },
    /// Convex hull of points \[m\].
    Polyhedron {
        /// The points.
        points: Vec<[f64; 3]>,
    },
}

impl ExactSpec {
    fn shape(&self) -> TrueShape {
        match self {
            ExactSpec::Ball { radius } => TrueShape::Ball { radius: *radius },
            ExactSpec::Circle { radius } => TrueShape::circle(*radius),
            ExactSpec::Rectangle { half_x, half_y } => TrueShape::rectangle(*half_x, *half_y),
            ExactSpec::Cuboid { half_extents } => TrueShape::Cuboid { half_extents: *half_extents },
            ExactSpec::Cylinder { radius, half_height } => {
                TrueShape::Cylinder { radius: *radius, half_height: *half_height }
            }
            ExactSpec::Cone { radius, half_height } => {
                TrueShape::Cone { radius: *radius, half_height: *half_height }
            }
            ExactSpec::Polyhedron { points } => TrueShape::ConvexPolyhedron { points: points.clone() },
        }
    }
}

/// Which construction a constraint uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintKindSpec {
    /// Chosen points (eq. 46): needs `points`.
    Points,
    /// Closest point of each link to a quadric (eqs. 39–45): `links` (default all).
    ClosestPoint,
    /// Euclidean distance to a circle/sphere (eqs. 48–55): `links` (default all).
    Euclidean,
}

/// One constraint set as a scenario file states it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// The construction.
    pub kind: ConstraintKindSpec,
    /// `(link, fraction)` pairs for `points`.
    pub points: Option<Vec<(usize, f64)>>,
    /// Link indices for `closest_point` and `euclidean` (default: every link).
    pub links: Option<Vec<usize>>,
    /// Penalty weight α.
    pub weight: f64,
    /// The penalty function.
    pub penalty: Penalty,
    /// Security margin d_s \[m\] (default 0).
    #[serde(default)]
    pub margin: f64,
    /// How the margin enters (default `paper`).
    #[serde(default)]
    pub margin_mode: MarginMode,
}

/// One obstacle, built.
#[derive(Debug)]
pub struct SceneObstacle {
    /// Name.
    pub name: String,
    /// Surface function (true size).
    pub shape: Superquadric,
    /// True shape, if known.
    pub exact: Option<TrueShape>,
    /// Motion, as the constraints see it (for a sensed obstacle: the sensor's reports).
    pub motion: Arc<dyn Motion>,
    /// Motion as it really happens (a sensed obstacle's recorded poses, without report rate and
    /// noise; otherwise the same as `motion`): what the clearance monitor measures against.
    pub truth: Arc<dyn Motion>,
    constraints: Vec<(f64, ObstacleConstraint)>,
}

impl SceneObstacle {
    /// The weighted constraint sets of this obstacle.
    pub fn constraints(&self) -> &[(f64, ObstacleConstraint)] {
        &self.constraints
    }
}

/// The obstacles of a scenario.
#[derive(Debug, Default)]
pub struct Scene {
    obstacles: Vec<SceneObstacle>,
    radii: Vec<f64>,
    avoid: bool,
    geometry: Arc<ArmGeometry>,
}

impl Scene {
    /// Builds the scene for `chain`. `default_radius` \[m\] applies to links without a collision radius;
    /// with obstacles, a link without either is an [`Error::LinkRadius`] (without obstacles the radii
    /// are unused and such links get 0). `avoid = false` keeps the obstacles (for clearance) but drops their constraints.
    pub fn build(
        specs: &[ObstacleSpec],
        chain: &Chain,
        default_radius: Option<f64>,
        avoid: bool,
    ) -> Result<Self> {
        let n = chain.dof();
        if let Some(r) = default_radius {
            if !(r >= 0.0 && r.is_finite()) {
                return Err(Error::parameter("robot.link_radius", r, "a finite radius >= 0 [m]"));
            }
        }
        let missing: Vec<String> = (0..n)
            .filter(|&k| chain.link_radius(k).is_none())
            .map(|k| chain.body_links(k).iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join("+"))
            .collect();
        if !specs.is_empty() && default_radius.is_none() && !missing.is_empty() {
            return Err(Error::LinkRadius { links: missing });
        }
        let radii: Vec<f64> =
            (0..n).map(|k| chain.link_radius(k).or(default_radius).unwrap_or(0.0)).collect();
        let geometry = ArmGeometry::segments(chain, &radii);
        Self::build_on(specs, chain, geometry, avoid)
    }

    /// Builds the scene for `chain` with the arm's body model `geometry` (the segment model or the
    /// collision bodies, [`crate::avoidance::arm`]): the closest-point and Euclidean constraints
    /// apply to the capsules of the listed links (default: every capsule a joint moves).
    pub fn build_on(
        specs: &[ObstacleSpec],
        chain: &Chain,
        geometry: ArmGeometry,
        avoid: bool,
    ) -> Result<Self> {
        let n = chain.dof();
        let radii: Vec<f64> = (0..n)
            .map(|k| {
                let caps = geometry.link_capsules(&[k]).unwrap_or_default();
                caps.iter().map(|&i| geometry.capsules()[i].radius).fold(0.0, f64::max)
            })
            .collect();
        let capsules: Arc<[ArmCapsule]> = geometry.capsules().into();
        let mut obstacles = Vec::with_capacity(specs.len());
        for (i, s) in specs.iter().enumerate() {
            let name = s.name.clone().unwrap_or_else(|| format!("obstacle{}", i + 1));
            let at = |what: &str| format!("obstacles[{i}] ({name}).{what}");
            s.shape.validate().map_err(|e| e.within(at("shape")))?;
            let motion: Arc<dyn Motion> = match (&s.motion, &s.pose) {
                (Some(m), _) => Arc::from(m.build().map_err(|e| e.within(at("motion")))?),
                (None, Some(p)) => {
                    Arc::from(MotionSpec::Static { pose: *p }.build().map_err(|e| e.within(at("pose")))?)
                }
                (None, None) => Arc::new(Static(Pose::identity())),
            };
            // What the clearance monitor measures against: the true motion (a sensed one without its
            // report rate and noise), not the avoidance's view of it.
            let truth: Arc<dyn Motion> = match &s.motion {
                Some(m @ MotionSpec::Samples { .. }) => {
                    Arc::from(m.truth().build().map_err(|e| e.within(at("motion")))?)
                }
                _ => motion.clone(),
            };
            let exact = match &s.exact {
                Some(e) => Some(e.shape()),
                None => default_exact(&s.shape),
            };
            if let Some(e) = &exact {
                e.validate().map_err(|e| e.within(at("exact")))?;
            }
            let mut constraints = vec![];
            for (j, c) in s.constraints.iter().enumerate() {
                let all = geometry.moving_capsules();
                let listed = |links: &Option<Vec<usize>>| -> Result<Vec<usize>> {
                    match links {
                        None => Ok(all.clone()),
                        Some(l) => geometry
                            .link_capsules(l)
                            .map_err(|e| e.within(format!("obstacles[{i}].constraints[{j}].links"))),
                    }
                };
                let kind = match c.kind {
                    ConstraintKindSpec::Points => {
                        ConstraintKind::Points(c.points.clone().ok_or_else(|| {
                            Error::parameter(
                                format!("obstacles[{i}].constraints[{j}].points"),
                                "missing",
                                "a list of [link, fraction] pairs",
                            )
                        })?)
                    }
                    ConstraintKindSpec::ClosestPoint => ConstraintKind::ClosestPoint(listed(&c.links)?),
                    ConstraintKindSpec::Euclidean => ConstraintKind::Euclidean(listed(&c.links)?),
                };
                if !c.weight.is_finite() {
                    return Err(Error::parameter(
                        format!("obstacles[{i}].constraints[{j}].weight"),
                        c.weight,
                        "a finite weight",
                    ));
                }
                let term = ObstacleConstraint::on_capsules(
                    format!("{name}:{}", j + 1),
                    kind,
                    s.shape,
                    c.margin,
                    c.margin_mode,
                    c.penalty,
                    motion.clone(),
                    capsules.clone(),
                    n,
                    exact.as_ref(),
                )
                .map_err(|e| e.within(at(&format!("constraints[{j}]"))))?
                .for_obstacle(i);
                constraints.push((c.weight, term));
            }
            obstacles.push(SceneObstacle { name, shape: s.shape, exact, motion, truth, constraints });
        }
        Ok(Scene { obstacles, radii, avoid, geometry: Arc::new(geometry) })
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[SceneObstacle] {
        &self.obstacles
    }

    /// Link capsule radii \[m\] (with collision bodies: the largest capsule radius of each link).
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// The arm's body model the constraints and the clearance use.
    pub fn geometry(&self) -> &Arc<ArmGeometry> {
        &self.geometry
    }

    /// Whether the constraints are active.
    pub fn avoids(&self) -> bool {
        self.avoid
    }

    /// The weighted constraint terms (none when avoidance is off).
    pub fn constraint_terms(&self) -> Vec<(f64, Box<dyn DynTerm>)> {
        if !self.avoid {
            return vec![];
        }
        self.obstacles
            .iter()
            .flat_map(|o| o.constraints.iter().map(|(w, c)| (*w, Box::new(c.clone()) as Box<dyn DynTerm>)))
            .collect()
    }

    /// A monitor measuring the exact clearance at every sample, and the promise gap of the
    /// constraints, if any obstacle has a true shape.
    pub fn monitor(&self, chain: &Chain) -> Result<Option<ClearanceMonitor>> {
        let mut obstacles = vec![];
        for (index, o) in self.obstacles.iter().enumerate() {
            if let Some(e) = &o.exact {
                let constraints = o.constraints.iter().map(|(_, c)| c.clone()).collect();
                obstacles.push(Monitored {
                    index,
                    shape: ExactShape::new(e)?,
                    motion: o.truth.clone(),
                    constraints,
                });
            }
        }
        if obstacles.is_empty() {
            return Ok(None);
        }
        Ok(Some(ClearanceMonitor { obstacles, geometry: self.geometry.clone(), chain: chain.clone() }))
    }
}

#[derive(Debug)]
struct Monitored {
    /// The obstacle's index in the scene (and among measured poses).
    index: usize,
    shape: ExactShape,
    motion: Arc<dyn Motion>,
    constraints: Vec<ObstacleConstraint>,
}

fn default_exact(shape: &Superquadric) -> Option<TrueShape> {
    match *shape {
        Superquadric::Circle { r } => Some(TrueShape::circle(r)),
        Superquadric::Sphere { r } => Some(TrueShape::Ball { radius: r }),
        Superquadric::SuperEllipse { a, b, .. } => Some(TrueShape::rectangle(a, b)),
        Superquadric::Even { a, b, c, .. } => Some(TrueShape::Cuboid { half_extents: [a, b, c] }),
        Superquadric::Cylindrical { r, h, .. } => Some(TrueShape::Cylinder { radius: r, half_height: h }),
        _ => None,
    }
}

/// Measures the exact clearance between the link capsules and the true obstacle shapes, and how far
/// it falls short of what the satisfied constraints promise.
#[derive(Debug)]
pub struct ClearanceMonitor {
    obstacles: Vec<Monitored>,
    geometry: Arc<ArmGeometry>,
    chain: Chain,
}

impl ClearanceMonitor {
    /// The clearance \[m\] at time `t` of the arm with `frames` to obstacle `o`, and the closest body
    /// ([`ArmGeometry::bodies`]; with the segment model body `k` is link `k`).
    fn obstacle_clearance(
        &self,
        o: &Monitored,
        t: f64,
        frames: &[Frame<f64>],
        poses: &[Pose],
    ) -> (f64, usize) {
        let pose = poses.get(o.index).copied().unwrap_or_else(|| o.motion.pose(t));
        let placement = Placement { rotation: pose.rotation, translation: pose.translation };
        let mut best = (f64::INFINITY, 0);
        for k in 0..self.geometry.bodies().len() {
            let d = o.shape.placed_signed_distance(&placement, &self.geometry.placed(k, frames));
            if d < best.0 {
                best = (d, k);
            }
        }
        best
    }

    /// The clearance \[m\] at time `t` for the arm with `frames` (minimum over obstacles), and the
    /// index of the closest link. `poses` are measured obstacle poses by scene index (empty: each
    /// obstacle's motion at `t`).
    pub fn clearance(&self, t: f64, frames: &[Frame<f64>], poses: &[Pose]) -> (f64, usize) {
        self.obstacles
            .iter()
            .map(|o| self.obstacle_clearance(o, t, frames, poses))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
    }
}

impl Monitor for ClearanceMonitor {
    fn observe(&mut self, t: f64, q: &[f64], frames: &[Frame<f64>], poses: &[Pose]) -> Observation {
        let mut clearance: Option<f64> = None;
        let mut gap: Option<f64> = None;
        let sample = crate::inverse::objective::SampleInfo { k: 0, t, q_prev: q, obstacles: poses };
        for o in 0..self.obstacles.len() {
            let (c, _) = self.obstacle_clearance(&self.obstacles[o], t, frames, poses);
            clearance = Some(clearance.map_or(c, |m| m.min(c)));
            for con in &mut self.obstacles[o].constraints {
                crate::inverse::objective::Term::begin_sample(con, &sample);
            }
            let ctx = crate::inverse::objective::TermContext { q, frames, q_prev: q, t, chain: &self.chain };
            for con in &self.obstacles[o].constraints {
                if con.satisfied(&ctx) {
                    let g = con.promised_clearance() - c;
                    gap = Some(gap.map_or(g, |m| m.max(g)));
                }
            }
        }
        Observation { clearance, promise_gap: gap, ..Observation::default() }
    }
}
