//! `elude.Robot`: a serial chain loaded from URDF (or a built-in), its forward kinematics and
//! Jacobian on numpy arrays.
//!
//! Frames: every pose is the tip frame in the base frame (the chain's root link): `x_base = R · x_tip
//! + p`. Units: metres, radians (metres for prismatic joints).

use std::path::PathBuf;

use elude::Chain;
use elude::control::{Bounds, LimitSettings};
use elude::kinematics::batch::tip_transforms_parallel;
use elude::kinematics::forward::{Frame, forward_f64, jacobian};
use elude::model::bodies::{Body, load_bodies, load_bodies_file};
use elude::model::srdf::{Srdf, load_srdf};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{array2, vector};

use crate::convert::{LimitArrays, PoseArrays};
use crate::errors::{IntoPy, guard, to_py, value_error};

/// A robot arm: the serial chain from a root link to a tip link.
///
/// Build one with ``Robot.from_urdf(path, tip, root=None, package_path=None)`` or
/// ``Robot.builtin("planar_4r" | "arm7")``. Joint vectors ``q`` are float64 arrays of shape
/// ``(dof,)`` in the order of ``joint_names`` [rad, or m for prismatic joints]. Poses are the tip
/// frame in the root link's frame: ``x_root = R @ x_tip + p`` [m].
#[pyclass(module = "elude", frozen)]
pub struct Robot {
    pub(crate) chain: Chain,
    bounds: Bounds,
    /// The URDF collision bodies per rigid part (`[0]` the base, `[k + 1]` moved by joint `k`), when
    /// they could be loaded: the arm's body model for avoidance by default.
    pub(crate) parts: Option<Vec<Vec<Body>>>,
    /// The SRDF given to `from_urdf` (its link names checked against the URDF): its
    /// `disable_collisions` pairs are skipped by self-collision avoidance.
    pub(crate) srdf: Option<Srdf>,
    frames: std::sync::Mutex<Vec<Frame<f64>>>,
}

impl Robot {
    pub(crate) fn new(chain: Chain) -> elude::Result<Self> {
        // The URDF's own limits, as they are (a joint without a velocity limit keeps ∞ here; a
        // controller refuses it unless its settings say otherwise).
        let bounds =
            Bounds::new(&chain, &LimitSettings { unbounded_velocity: true, ..LimitSettings::default() })?;
        let frames = vec![Frame::default(); chain.dof() + 1];
        Ok(Robot { chain, bounds, parts: None, srdf: None, frames: std::sync::Mutex::new(frames) })
    }

    /// The tip frame at `q` (length checked).
    fn tip(&self, q: &[f64]) -> elude::Result<Frame<f64>> {
        self.chain.check_q(q)?;
        let mut frames = self.frames.lock().unwrap_or_else(|e| e.into_inner());
        forward_f64(&self.chain, q, &mut frames);
        Ok(frames[self.chain.dof()])
    }
}

#[pymethods]
impl Robot {
    /// Loads the chain from the URDF file ``path`` ending at link ``tip``, starting at link ``root``
    /// (default: the tree's root). Fixed joints are folded into the links.
    ///
    /// ``package_path``: a folder or a list of folders where ``package://NAME/rest`` mesh URIs are
    /// looked up (as ``DIR/NAME/rest``). With it, the links' collision bodies (meshes as convex
    /// hulls) are loaded and checked, and listed by ``bodies``; a mesh that cannot be found or read
    /// raises ``ValueError``. Without it, the collision bodies are loaded when they need no package
    /// root (primitives, relative mesh paths), and otherwise left out (``bodies`` is empty).
    ///
    /// ``srdf``: an SRDF file (MoveIt's companion of the URDF) whose ``disable_collisions`` pairs
    /// self-collision avoidance skips (``Controller(settings={"self_collision": {...}})``); its link
    /// names are checked against every link of the URDF.
    ///
    /// Raises ``ValueError`` for a missing or malformed file, an unknown link, or an SRDF naming a
    /// link the URDF lacks (the message names the element and the valid choices).
    #[staticmethod]
    #[pyo3(signature = (path, tip, root=None, package_path=None, srdf=None))]
    fn from_urdf(
        path: PathBuf,
        tip: &str,
        root: Option<&str>,
        package_path: Option<&Bound<'_, PyAny>>,
        srdf: Option<PathBuf>,
    ) -> PyResult<Self> {
        let roots: Vec<PathBuf> = match package_path {
            None => vec![],
            Some(p) => match p.extract::<PathBuf>() {
                Ok(one) => vec![one],
                Err(_) => p
                    .extract::<Vec<PathBuf>>()
                    .map_err(|_| value_error("package_path: expected a folder or a list of folders"))?,
            },
        };
        guard(|| {
            let chain = elude::model::urdf::load_file(&path, root, Some(tip), &[]).py()?;
            let mut robot = Robot::new(chain).py()?;
            robot.parts = if roots.is_empty() {
                // Without package roots, only bodies that need none (primitives, relative mesh paths).
                load_bodies_file(&path, &robot.chain, &[]).ok()
            } else {
                Some(load_bodies_file(&path, &robot.chain, &roots).py()?)
            }
            .filter(|parts| parts.iter().any(|p| !p.is_empty()));
            if let Some(file) = srdf {
                let srdf = load_srdf(&file).py()?;
                let links = elude::model::urdf::link_names_file(&path).py()?;
                srdf.check_links(&links.iter().map(String::as_str).collect::<Vec<_>>()).py()?;
                robot.srdf = Some(srdf);
            }
            Ok(robot)
        })
    }

    /// A built-in robot: ``"planar_4r"`` (4 revolute joints in the plane, 0.5 m links),
    /// ``"planar_<n>r"``, or ``"arm7"`` (a 7-joint spatial arm). Raises ``ValueError`` for another
    /// name (the message lists the valid ones).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        guard(|| {
            let mut robot = Robot::new(elude::model::robots::builtin(name).py()?).py()?;
            if name == "arm7" {
                let parts =
                    load_bodies(elude::model::robots::ARM7_URDF, "arm7.urdf", &robot.chain, &[], None)
                        .py()?;
                robot.parts = Some(parts);
            }
            Ok(robot)
        })
    }

    /// The ``disable_collisions`` pairs of the SRDF given to ``from_urdf``: ``(link1, link2,
    /// reason)`` tuples in document order (empty without an SRDF).
    #[getter]
    fn srdf_pairs(&self) -> Vec<(String, String, String)> {
        self.srdf.as_ref().map(|s| s.pairs.clone()).unwrap_or_default()
    }

    /// The robot's name (URDF ``<robot name>``).
    #[getter]
    fn name(&self) -> &str {
        self.chain.name()
    }

    /// Number of actuated joints ``n``.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// The actuated joints' names, in the order of ``q``.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joint_names().into_iter().map(String::from).collect()
    }

    /// The root (base) link.
    #[getter]
    fn root_link(&self) -> &str {
        self.chain.root_link()
    }

    /// The tip link.
    #[getter]
    fn tip_link(&self) -> &str {
        self.chain.tip_link()
    }

    /// ``(lower, upper, velocity)``: three float64 arrays of shape ``(n,)``: the URDF position limits
    /// [rad or m] (``-inf``/``inf`` for continuous joints) and velocity limits [rad/s or m/s]
    /// (``inf`` where the URDF gives none).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> LimitArrays<'py> {
        let b = &self.bounds;
        (
            PyArray1::from_slice(py, &b.lower),
            PyArray1::from_slice(py, &b.upper),
            PyArray1::from_slice(py, &b.velocity),
        )
    }

    /// The URDF collision bodies (empty when the URDF has none, or when its meshes need a
    /// ``package_path`` that was not given): one dict per body with ``part`` (0: the base, ``k + 1``:
    /// moved by joint ``k``), ``link``, ``kind`` (sphere, capsule, cylinder, box, mesh), ``source``
    /// and ``volume`` [m³]. A ``Controller`` avoids obstacles with these bodies (enclosed by capsules)
    /// when they are present, else with capsules on the segments between joint origins.
    #[getter]
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        let all = self.parts.iter().flatten().enumerate().flat_map(|(k, v)| v.iter().map(move |b| (k, b)));
        for (part, b) in all {
            let d = PyDict::new(py);
            d.set_item("part", part)?;
            d.set_item("link", &b.link)?;
            d.set_item("kind", b.shape.kind())?;
            d.set_item("source", &b.source)?;
            d.set_item("volume", b.shape.volume())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Forward kinematics of the tip: ``(position (3,), rotation (3, 3))`` at ``q`` (shape ``(n,)``).
    /// The rotation's columns are the tip axes in the base frame. Raises ``ValueError`` for a wrong
    /// length or a non-finite value.
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<PoseArrays<'py>> {
        guard(|| {
            let q = vector(q, "q", self.chain.dof())?;
            let tip = self.tip(&q).py()?;
            let r = PyArray2::zeros(py, [3, 3], false);
            {
                let mut w = r.readwrite();
                let s = w.as_slice_mut().map_err(|e| value_error(e.to_string()))?;
                s.copy_from_slice(tip.r.as_flattened());
            }
            Ok((PyArray1::from_slice(py, &tip.p), r))
        })
    }

    /// The geometric Jacobian of the tip at ``q``: shape ``(6, n)``, rows ``[vx, vy, vz, wx, wy,
    /// wz]`` (velocity of the tip origin [m/s] and angular velocity [rad/s] per unit joint speed), in
    /// the base frame.
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let n = self.chain.dof();
            let q = vector(q, "q", n)?;
            let j = jacobian(&self.chain, &q).py()?;
            let out = PyArray2::zeros(py, [6, n], false);
            {
                let mut w = out.readwrite();
                let s = w.as_slice_mut().map_err(|e| value_error(e.to_string()))?;
                for r in 0..6 {
                    for c in 0..n {
                        s[r * n + c] = j[(r, c)];
                    }
                }
            }
            Ok(out)
        })
    }

    /// Forward kinematics of many configurations: ``Q`` of shape ``(m, n)`` gives the tip poses as
    /// homogeneous matrices, shape ``(m, 4, 4)`` (``T[:3, :3]`` the rotation, ``T[:3, 3]`` the
    /// position [m]). Computed in Rust, without the Python interpreter lock, by the library's batch
    /// kernel (four configurations at a time in vector registers, sines and cosines included;
    /// batches of 2048 rows or more spread over the cores): equal to ``fk`` of each row to the last
    /// bit. A float64 C-contiguous
    /// ``Q`` is read in place. Raises ``ValueError`` for a wrong shape or a non-finite value.
    fn fk_batch<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        guard(|| {
            let n = self.chain.dof();
            let a = array2(q, "Q")?;
            let shape = a.shape();
            if shape[1] != n {
                return Err(value_error(format!("Q: expected shape (m, {n}), got {shape:?}")));
            }
            let m = shape[0];
            // A C-contiguous input is read in place (one borrow); any other layout (Fortran order,
            // strides), row by row into a copy. (`as_slice` also accepts Fortran order: not row-major.)
            let copied: Vec<f64>;
            let qs: &[f64] = match a.as_slice() {
                Ok(s) if a.is_c_contiguous() => s,
                _ => {
                    copied = a.as_array().iter().copied().collect();
                    &copied
                }
            };
            let out = PyArray3::zeros(py, [m, 4, 4], false);
            {
                let mut w = out.readwrite();
                let s = w.as_slice_mut().map_err(|e| value_error(e.to_string()))?;
                let chain = &self.chain;
                // The interpreter lock released: the kernel checks the values (finite) as it goes.
                py.detach(|| tip_transforms_parallel(chain, qs, s)).map_err(|e| match e {
                    elude::Error::Parameter { value, .. } => {
                        let i = qs.iter().position(|v| !v.is_finite()).unwrap_or(0);
                        value_error(format!("Q[{}, {}] = {value}: expected a finite number", i / n, i % n))
                    }
                    e => to_py(e),
                })?;
            }
            Ok(out)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot('{}', {} joints, {} -> {})",
            self.chain.name(),
            self.chain.dof(),
            self.chain.root_link(),
            self.chain.tip_link()
        )
    }
}
