//! `elude.Controller`: the library's per-tick controller ([`elude::control::Controller`]) for loops
//! that know the target and the obstacles only at run time, and its per-tick `elude.Output`.
//!
//! Frames and units: targets and obstacle poses in the robot's base frame (its root link), positions
//! [m], rotations as 3×3 matrices whose columns are the frame's axes; joint values [rad or m]. The
//! objective terms and obstacles are dicts with the keys of a scenario file's `[[objective]]` and
//! `[[obstacles]]` tables (read by the same serde structures), the settings the keys `dt`,
//! `sensor_timeout`, `link_radius`, `geometry`, `avoid`, `solver` (the `[solver]` table), `limits`
//! (the `[limits]` table) and `self_collision` (the `[self_collision]` table). Self-clearances are
//! signed distances [m] between the arm's own bodies (negative: penetration).

use std::sync::Arc;

use elude::avoidance::arm::{ArmGeometry, Geometry};
use elude::avoidance::monitor::{Monitor, Monitors};
use elude::avoidance::obstacle::motion::Pose;
use elude::avoidance::scene::{ObstacleSpec, Scene};
use elude::avoidance::self_collision::SelfCollisionSpec;
use elude::control::{ControllerSettings, LimitSettings, Twist};
use elude::inverse::extended::Problem;
use elude::inverse::objective::Objective;
use elude::inverse::task::{Target, Task};
use elude::runs::scenario::{SolverSpec, TermError, TermSpec};
use elude::scalar::IDENTITY;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use serde::Deserialize;

use crate::convert::{LimitArrays, PoseArrays};
use crate::convert::{finite, floats, from_python, mat3, rows3, vec3, vector, vector_any};
use crate::errors::{IntoPy, guard, to_py, value_error};
use crate::robot::Robot;
use crate::term::{ErrorSlot, PythonTerm};

/// The `settings` dict of a [`Controller`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerSpec {
    /// Tick period [s] (default 0.001).
    #[serde(default = "millisecond")]
    dt: f64,
    /// How long [s] an obstacle pose is extrapolated before it is reported stale (default 0.1).
    #[serde(default = "tenth")]
    sensor_timeout: f64,
    /// Collision radius [m] of links without one in the URDF (segment geometry, needed with obstacles
    /// for such links).
    link_radius: Option<f64>,
    /// The arm's body model: `collision` (the robot's URDF collision bodies, enclosed by capsules) or
    /// `segments` (capsules between joint origins). Default: `collision` when the robot has bodies
    /// ([`Robot::bodies`](crate::robot::Robot)), else `segments`.
    geometry: Option<elude::avoidance::arm::Geometry>,
    /// Whether the obstacles' constraints act (default true; false: clearance only measured).
    #[serde(default = "yes")]
    avoid: bool,
    /// The scenario file's `[solver]` table.
    #[serde(default)]
    solver: SolverSpec,
    /// The scenario file's `[limits]` table.
    #[serde(default)]
    limits: LimitSettings,
    /// The scenario file's `[self_collision]` table: self-collision avoidance (or, with `avoid =
    /// false`, only the self-clearance measured). Absent: no self-collision check.
    self_collision: Option<SelfCollisionSpec>,
}

fn millisecond() -> f64 {
    0.001
}
fn tenth() -> f64 {
    0.1
}
fn yes() -> bool {
    true
}

/// The per-tick controller: every call of ``step`` returns joint commands that track a target pose
/// while the whole arm avoids the obstacles, within the joint position and velocity limits.
///
/// ``Controller(robot, task="pose", objective=None, obstacles=None, settings=None, q0=None)``
///
/// * ``task``: ``"pose"`` (position and orientation), ``"position"`` or ``"planar"`` (x, y).
/// * ``objective``: list of terms minimised in the null space of the task: dicts as in a scenario
///   file's ``[[objective]]`` (``{"kind": "min_displacement", "weight": 1.0}``, ``"posture"``,
///   ``"joint_limits"``) or ``PythonTerm`` objects. Default: ``[{"kind": "min_displacement"}]``.
/// * ``obstacles``: list of dicts as in a scenario file's ``[[obstacles]]`` (``name``, ``shape``,
///   ``pose``, ``constraints``…). Their poses come from the loop (``step(obstacle_poses=…)`` or
///   ``set_obstacle_pose``), starting from the dict's ``pose`` (or its motion at t = 0); a pose not
///   updated for ``sensor_timeout`` seconds is held and reported (fault ``obstacle_stale``).
/// * ``settings``: dict with ``dt`` [s] (default 0.001), ``sensor_timeout`` [s] (0.1),
///   ``geometry``: the arm's body model, ``"collision"`` (the robot's URDF collision bodies enclosed
///   by capsules; the default when ``robot.bodies`` is not empty) or ``"segments"`` (capsules between
///   joint origins), ``link_radius`` [m] (segments: for links without a collision radius in the
///   URDF), ``avoid`` (True),
///   ``solver`` (a scenario file's ``[solver]`` table), ``limits`` (its ``[limits]`` table) and
///   ``self_collision`` (its ``[self_collision]`` table: ``avoid`` (True; False: the
///   self-clearance is only measured), ``weight`` (1), ``penalty``
///   (``{"kind": "limited_internal", "h0": -0.01}``), ``margin`` [m] (0.01) and ``disabled`` (link
///   pairs never checked)). With it, the arm's non-adjacent bodies are kept apart, except the
///   pairs the robot's SRDF (``Robot.from_urdf(..., srdf=...)``) or ``disabled`` exclude; each
///   ``Output`` then reports ``self_clearance`` and ``self_pair``.
/// * ``q0``: the start configuration, shape ``(n,)``, within the joint ranges (required).
///
/// Raises ``ValueError`` for an unknown key or kind (the message lists the valid ones), a wrong
/// length, a non-finite value or a robot link without a collision radius when obstacles are given.
#[pyclass(module = "elude")]
pub struct Controller {
    /// The library controller (its monitor is `Send` but not `Sync`: the mutex makes the Python object
    /// shareable; `&mut self` methods reach it without locking).
    inner: std::sync::Mutex<elude::Controller>,
    task: Task,
    rotation: [[f64; 3]; 3],
    obstacle_names: Vec<String>,
    slots: Vec<ErrorSlot>,
    /// The arm's body model (names the self-clearance's pair).
    geometry: Arc<ArmGeometry>,
    /// The link pairs whose self-clearance is measured, as `link_a – link_b`, each once.
    self_pairs: Vec<String>,
}

/// What one tick did.
///
/// ``q``, ``qd``: the command and its velocity ``(q_k − q_{k−1}) / dt`` (shape ``(n,)``);
/// ``status``: ``converged``, ``lagging`` (a limit kept the tip behind the target), ``unreachable``,
/// ``obstructed`` (inside an obstacle's margin), ``iteration_limit``, …; ``error``: tip position error
/// [m]; ``orientation_error`` [rad]; ``clearance``: exact distance of the arm's link capsules to the
/// obstacles [m] (``None`` without obstacles); ``self_clearance``: exact smallest distance between
/// the arm's checked body pairs [m] (``None`` without ``settings["self_collision"]``) and
/// ``self_pair``, that pair as ``"link_a – link_b"``; ``limited``: the limits that acted
/// (``position``, ``velocity``, ``acceleration``, ``scaled``, ``obstacle``); ``faults``: input faults
/// and contacts (``target_refused``, ``obstacle_stale``, ``collision``, ``self_collision``);
/// ``iterations``, ``k``, ``t`` [s].
#[pyclass(module = "elude", frozen)]
pub struct Output {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// The tick's outcome.
    #[pyo3(get)]
    status: &'static str,
    /// Tip position error [m].
    #[pyo3(get)]
    error: f64,
    /// Tip orientation error [rad] (0 unless the task is a pose).
    #[pyo3(get)]
    orientation_error: f64,
    /// Exact clearance [m], ``None`` when not measured.
    #[pyo3(get)]
    clearance: Option<f64>,
    /// Exact self-clearance [m] (negative: the arm penetrates itself), ``None`` when not measured.
    #[pyo3(get)]
    self_clearance: Option<f64>,
    /// The body pair at the self-clearance, ``"link_a – link_b"`` (``None`` when not measured).
    #[pyo3(get)]
    self_pair: Option<String>,
    limited: elude::control::Limited,
    faults: elude::control::Faults,
    /// Corrections of the extended model's solve.
    #[pyo3(get)]
    iterations: usize,
    /// Tick index (1 for the first tick).
    #[pyo3(get)]
    k: usize,
    /// Tick time k·dt [s].
    #[pyo3(get)]
    t: f64,
}

fn labels(label: String) -> Vec<String> {
    label.split('+').filter(|s| !s.is_empty()).map(String::from).collect()
}

#[pymethods]
impl Output {
    /// The joint command, shape (n,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q)
    }

    /// The command's velocity, shape (n,).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.qd)
    }

    /// The command's acceleration by backward differences, shape (n,) [rad/s²].
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.qdd)
    }

    /// The limits that acted (empty when none).
    #[getter]
    fn limited(&self) -> Vec<String> {
        labels(self.limited.label())
    }

    /// Input faults (empty when none).
    #[getter]
    fn faults(&self) -> Vec<String> {
        labels(self.faults.label())
    }

    fn __repr__(&self) -> String {
        format!(
            "Output(k={}, status='{}', error={:.3e}, clearance={:?}, self_clearance={:?}, limited={:?})",
            self.k,
            self.status,
            self.error,
            self.clearance,
            self.self_clearance,
            self.limited()
        )
    }
}

/// An obstacle pose: a position (3,), a homogeneous matrix (4, 4), or a (position, rotation) pair.
fn pose_of(obj: &Bound<'_, PyAny>) -> PyResult<Pose> {
    if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() == 2 {
            let p = vec3(&t.get_item(0)?, "obstacle position")?;
            let r = mat3(&t.get_item(1)?, "obstacle rotation")?;
            return Ok(Pose { rotation: r, translation: p });
        }
    }
    let f = floats(obj, "obstacle pose")?;
    let d = &f.data;
    let pose = match f.shape.as_slice() {
        [3] => Pose { rotation: IDENTITY, translation: [d[0], d[1], d[2]] },
        [4, 4] => Pose {
            rotation: [[d[0], d[1], d[2]], [d[4], d[5], d[6]], [d[8], d[9], d[10]]],
            translation: [d[3], d[7], d[11]],
        },
        shape => {
            return Err(value_error(format!(
                "obstacle pose: expected a position (3,), a (4, 4) matrix or a (position, rotation) pair, got shape {shape:?}"
            )));
        }
    };
    finite("obstacle position", &pose.translation)?;
    Ok(pose)
}

fn lock(m: &std::sync::Mutex<elude::Controller>) -> std::sync::MutexGuard<'_, elude::Controller> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn inner_mut(m: &mut std::sync::Mutex<elude::Controller>) -> &mut elude::Controller {
    m.get_mut().unwrap_or_else(|p| p.into_inner())
}

impl Controller {
    fn index(&self, key: &Bound<'_, PyAny>) -> PyResult<usize> {
        if let Ok(i) = key.extract::<usize>() {
            let n = self.obstacle_names.len();
            if i >= n {
                return Err(to_py(elude::Error::parameter(
                    "obstacle index",
                    i,
                    format!("an index in 0..{n}"),
                )));
            }
            return Ok(i);
        }
        let name: String =
            key.extract().map_err(|_| value_error("obstacle: expected an index (int) or a name (str)"))?;
        lock(&self.inner).obstacle_index(&name).py()
    }

    fn raise_term_errors(&self) -> PyResult<()> {
        for s in &self.slots {
            if let Some(e) = s.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(e);
            }
        }
        Ok(())
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (robot, task="pose", objective=None, obstacles=None, settings=None, q0=None))]
    fn new(
        py: Python<'_>,
        robot: PyRef<'_, Robot>,
        task: &str,
        objective: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        settings: Option<&Bound<'_, PyAny>>,
        q0: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let chain = robot.chain.clone();
            let n = chain.dof();
            let task: Task = from_python(&task.into_pyobject(py)?.into_any(), "task")?;
            let spec: ControllerSpec = match settings {
                Some(s) => from_python(s, "settings")?,
                None => from_python(&PyDict::new(py).into_any(), "settings")?,
            };
            let q0 = match q0 {
                Some(q) => vector(q, "q0", n)?,
                None => {
                    return Err(value_error(format!(
                        "q0: required: the start configuration, shape ({n},), within the joint ranges \
                         (a scenario file's start rule, q0 or the IK of the path's first point, needs a path: \
                         use elude.Scenario)"
                    )));
                }
            };
            chain.check_q(&q0).map_err(|e| to_py(e.within("q0")))?;
            let mut objective_terms = Objective::new();
            let mut slots = vec![];
            let items: Vec<Bound<'_, PyAny>> = match objective {
                Some(list) => list
                    .try_iter()
                    .map_err(|_| value_error("objective: expected a list of terms"))?
                    .collect::<PyResult<_>>()?,
                None => vec![PyDict::new(py).into_any()],
            };
            for (i, item) in items.iter().enumerate() {
                if let Ok(term) = item.cast::<PythonTerm>() {
                    let slot = ErrorSlot::default();
                    let t = term.get();
                    let f = t.build(py, n, &slot).map_err(|e| to_py(e.within(format!("objective[{i}]"))))?;
                    objective_terms.push(t.weight, Box::new(f)).py()?;
                    slots.push(slot);
                    continue;
                }
                // The default term: an empty dict means min_displacement.
                let spec: TermSpec =
                    if item.cast::<PyDict>().is_ok_and(|d| d.is_empty()) && objective.is_none() {
                        TermSpec::MinDisplacement { weight: 1.0, mu: None }
                    } else {
                        from_python(item, &format!("objective[{i}]"))?
                    };
                let (w, term) = spec.build(&chain, &q0).map_err(|e| match e {
                    TermError::Length { field, got } => value_error(format!(
                        "objective[{i}].{field} has {got} values; the robot has {n} joints"
                    )),
                    TermError::Invalid(e) => to_py(e.within(format!("objective[{i}]"))),
                })?;
                objective_terms.push(w, term).py()?;
            }
            let specs: Vec<ObstacleSpec> = match obstacles {
                Some(o) => from_python(o, "obstacles")?,
                None => vec![],
            };
            let geometry = match (spec.geometry, &robot.parts) {
                (Some(Geometry::Segments), _) | (None, None) => None,
                (Some(Geometry::Collision) | None, Some(parts)) => {
                    Some(ArmGeometry::collision(&chain, parts).py()?)
                }
                (Some(Geometry::Collision), None) => {
                    return Err(value_error(
                        "settings.geometry = \"collision\": the robot has no collision bodies (its URDF has no \
                         <collision> elements, or its meshes need Robot.from_urdf(..., package_path=...)); \
                         use \"segments\" with settings.link_radius",
                    ));
                }
            };
            let scene = match geometry {
                Some(g) => Scene::build_on(&specs, &chain, g, spec.avoid),
                None => Scene::build(&specs, &chain, spec.link_radius, spec.avoid),
            }
            .py()?;
            for (w, term) in scene.constraint_terms() {
                objective_terms.push(w, term).py()?;
            }
            let geometry = scene.geometry().clone();
            // The scene's clearance monitor and the self-clearance one, observed together.
            let mut monitors: Vec<Box<dyn Monitor>> = vec![];
            if let Some(m) = scene.monitor(&chain).py()? {
                monitors.push(Box::new(m));
            }
            let mut self_pairs = vec![];
            if let Some(sc) = &spec.self_collision {
                let parts = sc
                    .build(geometry.clone(), robot.srdf.as_ref())
                    .map_err(|e| to_py(e.within("settings")))?;
                for &pair in parts.monitor.pairs() {
                    let name = geometry.pair_name(pair);
                    if !self_pairs.contains(&name) {
                        self_pairs.push(name);
                    }
                }
                monitors.push(Box::new(parts.monitor));
                if let Some((w, term)) = parts.term {
                    objective_terms.push(w, Box::new(term)).py()?;
                }
            }
            let solver = spec.solver.settings();
            solver.validate().map_err(|e| to_py(e.within("settings.solver")))?;
            let problem = Problem { chain: chain.clone(), task, objective: objective_terms };
            problem.validate().py()?;
            let mut cs = ControllerSettings::new(solver, spec.limits, spec.dt);
            cs.sensor_timeout = spec.sensor_timeout;
            let controller = elude::Controller::new(problem, cs, &q0).py()?.with_scene(&scene);
            let controller = if monitors.is_empty() {
                controller
            } else {
                controller.with_monitor(Box::new(Monitors(monitors))).0
            };
            let rotation = controller.frames()[n].r;
            let obstacle_names = scene.obstacles().iter().map(|o| o.name.clone()).collect();
            Ok(Controller {
                inner: std::sync::Mutex::new(controller),
                task,
                rotation,
                obstacle_names,
                slots,
                geometry,
                self_pairs,
            })
        })
    }

    /// One tick towards the target: ``position`` (3,) [m] (planar tasks: 2 or 3 values),
    /// ``rotation`` (3, 3) for pose tasks (``None``: the last one given, initially the tip's at
    /// ``q0``), ``obstacle_poses``: ``None``, a list with one entry per obstacle (``None`` to skip
    /// one) or a dict ``{name: pose}``, each pose a position (3,), a (4, 4) matrix or a
    /// ``(position, rotation)`` pair, measured now. Returns the ``Output``; the command is
    /// ``output.q``.
    ///
    /// A wrong shape, a non-finite target, or a rotation that is not a proper rotation (not
    /// orthonormal, or mirrored with det −1) raises ``ValueError`` and leaves the controller
    /// unchanged (no tick is taken).
    #[pyo3(signature = (position, rotation=None, obstacle_poses=None))]
    fn step(
        &mut self,
        position: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
        obstacle_poses: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Output> {
        guard(|| {
            let p = vector_any(position, "position")?;
            let len = p.len();
            let planar = self.task == Task::Planar;
            if !(len == 3 || planar && len == 2) {
                return Err(to_py(elude::Error::Dimension { what: "position", expected: 3, got: len }));
            }
            let position = [p[0], p[1], if len == 3 { p[2] } else { 0.0 }];
            let rotation = match rotation {
                Some(r) => rows3(&floats(r, "rotation")?, "rotation")?,
                None => self.rotation,
            };
            let target = Target { position, rotation };
            if !target.is_finite() {
                return Err(value_error(format!(
                    "target: position {position:?} / rotation {rotation:?}: expected finite values \
                     (the controller is left unchanged)"
                )));
            }
            if !elude::inverse::task::proper_rotation(&rotation) {
                return Err(value_error(format!(
                    "rotation {rotation:?}: expected a proper rotation (orthonormal, det = +1; a mirrored \
                     frame is refused; the controller is left unchanged)"
                )));
            }
            self.rotation = rotation;
            if let Some(poses) = obstacle_poses {
                if let Ok(d) = poses.cast::<PyDict>() {
                    for (k, v) in d.iter() {
                        let i = self.index(&k)?;
                        let pose = pose_of(&v)?;
                        inner_mut(&mut self.inner).set_obstacle_pose(i, &pose, None).py()?;
                    }
                } else if !poses.is_none() {
                    let list: Vec<Bound<'_, PyAny>> = poses
                        .try_iter()
                        .map_err(|_| value_error("obstacle_poses: expected a list or a dict"))?
                        .collect::<PyResult<_>>()?;
                    let n = self.obstacle_names.len();
                    if list.len() != n {
                        return Err(to_py(elude::Error::Dimension {
                            what: "obstacle_poses (one entry per obstacle)",
                            expected: n,
                            got: list.len(),
                        }));
                    }
                    for (i, v) in list.iter().enumerate() {
                        if !v.is_none() {
                            let pose = pose_of(v)?;
                            inner_mut(&mut self.inner).set_obstacle_pose(i, &pose, None).py()?;
                        }
                    }
                }
            }
            let tick = inner_mut(&mut self.inner).step(&target);
            self.raise_term_errors()?;
            Ok(Output {
                q: inner_mut(&mut self.inner).q().to_vec(),
                qd: inner_mut(&mut self.inner).qd().to_vec(),
                qdd: inner_mut(&mut self.inner).qdd().to_vec(),
                status: tick.status.name(),
                error: tick.error.position,
                orientation_error: tick.error.orientation,
                clearance: tick.observation.clearance,
                self_clearance: tick.observation.self_clearance,
                self_pair: tick.observation.self_pair.map(|p| self.geometry.pair_name(p)),
                limited: tick.limited,
                faults: tick.faults,
                iterations: tick.report.iterations,
                k: tick.k,
                t: tick.t,
            })
        })
    }

    /// Sets an obstacle's pose measured now (by index or name), applied from the next tick:
    /// ``position`` (3,) [m], ``rotation`` (3, 3) (default identity), and optionally its velocity
    /// ``linear`` [m/s] and ``angular`` [rad/s] (base frame) with which the controller extrapolates
    /// it for up to ``sensor_timeout``. Raises ``ValueError`` for an unknown obstacle or a non-finite
    /// or non-orthonormal pose.
    #[pyo3(signature = (obstacle, position, rotation=None, linear=None, angular=None))]
    fn set_obstacle_pose(
        &mut self,
        obstacle: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
        linear: Option<&Bound<'_, PyAny>>,
        angular: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard(|| {
            let i = self.index(obstacle)?;
            let translation = vec3(position, "position")?;
            let rotation = match rotation {
                Some(r) => mat3(r, "rotation")?,
                None => IDENTITY,
            };
            let twist = match (linear, angular) {
                (None, None) => None,
                (l, a) => Some(Twist {
                    linear: l.map(|l| vec3(l, "linear")).transpose()?.unwrap_or_default(),
                    angular: a.map(|a| vec3(a, "angular")).transpose()?.unwrap_or_default(),
                }),
            };
            inner_mut(&mut self.inner)
                .set_obstacle_pose(i, &Pose { rotation, translation }, twist.as_ref())
                .py()
        })
    }

    /// Restarts from ``q`` at rest, keeping the tick count and the obstacles.
    fn reset(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let c = inner_mut(&mut self.inner);
            let q = vector(q, "q", c.problem().dof())?;
            c.reset(&q).py()
        })
    }

    /// The last command, shape (n,) (``q0`` before the first tick).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, lock(&self.inner).q())
    }

    /// The last command's velocity, shape (n,).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, lock(&self.inner).qd())
    }

    /// The tip pose at the last command: ``(position (3,), rotation (3, 3))``.
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> PyResult<PoseArrays<'py>> {
        let c = lock(&self.inner);
        let f = c.frames()[c.problem().dof()];
        let rows: Vec<Vec<f64>> = f.r.iter().map(|r| r.to_vec()).collect();
        Ok((
            PyArray1::from_slice(py, &f.p),
            PyArray2::from_vec2(py, &rows).map_err(|e| value_error(e.to_string()))?,
        ))
    }

    /// The tick period [s].
    #[getter]
    fn dt(&self) -> f64 {
        lock(&self.inner).dt()
    }

    /// Ticks done.
    #[getter]
    fn ticks(&self) -> usize {
        lock(&self.inner).ticks()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        lock(&self.inner).problem().dof()
    }

    /// The task: ``pose``, ``position`` or ``planar``.
    #[getter]
    fn task(&self) -> &'static str {
        self.task.name()
    }

    /// The obstacles' names, in index order.
    #[getter]
    fn obstacle_names(&self) -> Vec<String> {
        self.obstacle_names.clone()
    }

    /// The link pairs whose self-clearance is checked (``settings["self_collision"]``), each
    /// ``"link_a – link_b"`` once (whatever the number of bodies of the links): the bodies of
    /// non-adjacent parts, without the pairs of the robot's SRDF and of ``disabled``. Empty without
    /// self-collision settings.
    #[getter]
    fn self_pairs(&self) -> Vec<String> {
        self.self_pairs.clone()
    }

    /// The joint limits in force: ``(lower, upper, velocity)`` arrays of shape (n,).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> LimitArrays<'py> {
        let c = lock(&self.inner);
        let b = c.bounds();
        (
            PyArray1::from_slice(py, &b.lower),
            PyArray1::from_slice(py, &b.upper),
            PyArray1::from_slice(py, &b.velocity),
        )
    }

    /// The acceleration and jerk limits in force: ``(acceleration, jerk)`` arrays of shape (n,)
    /// (``inf`` where a joint has none).
    #[getter]
    fn rate_limits<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let c = lock(&self.inner);
        let b = c.bounds();
        (PyArray1::from_slice(py, &b.acceleration), PyArray1::from_slice(py, &b.jerk))
    }

    /// The objective terms' names with their weights.
    #[getter]
    fn objective<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for wt in lock(&self.inner).problem().objective.terms() {
            list.append((wt.term.name().to_string(), wt.weight))?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> String {
        let c = lock(&self.inner);
        format!(
            "Controller('{}' task, {} joints, dt={} s, obstacles={:?}, ticks={})",
            self.task.name(),
            c.problem().dof(),
            c.dt(),
            self.obstacle_names,
            c.ticks()
        )
    }
}
