//! `elude.Scenario` (a scenario file with its variants), its run's `elude.Result`, and
//! `elude.suite()` (the built-in scenarios): the same runs as `elude run`, with the recorded samples
//! as numpy arrays.

use std::path::PathBuf;

use elude::runs::scenario::ScenarioFile;
use elude::runs::suite as runs_suite;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors::{IntoPy, guard};

/// A scenario file (TOML) with its named variants, as ``elude run`` reads it.
///
/// ``Scenario.load(path)`` reads a file; ``Scenario.builtin(name)`` and ``suite()`` give the built-in
/// ones. ``run(variant)`` tracks the scenario's path with the per-tick controller and returns a
/// ``Result``.
#[pyclass(module = "elude", frozen)]
pub struct Scenario {
    file: ScenarioFile,
}

#[pymethods]
impl Scenario {
    /// Reads a scenario file; relative paths in it (URDF, sensor CSV) are relative to its folder.
    /// Raises ``ValueError`` for a missing or malformed file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| Ok(Scenario { file: ScenarioFile::load(&path).py()? }))
    }

    /// A built-in scenario by name (see ``suite()``).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        guard(|| Ok(Scenario { file: runs_suite::builtin(name).py()? }))
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.file.name
    }

    /// The variant names, in file order (empty when the file has none).
    #[getter]
    fn variants(&self) -> Vec<String> {
        self.file.variant_names().into_iter().map(String::from).collect()
    }

    /// The robot file the scenario names when that file does not exist (such a scenario cannot run
    /// here), else ``None``.
    #[getter]
    fn missing_robot(&self) -> Option<PathBuf> {
        self.file.missing_robot()
    }

    /// Runs the base document (``variant=None``) or a variant, exactly as ``elude run`` does (the
    /// clearance monitor attached, the joint limits of the file), and returns the ``Result``. The
    /// interpreter lock is released while it runs. Raises ``ValueError`` for an unknown variant or an
    /// invalid scenario.
    #[pyo3(signature = (variant=None))]
    fn run(&self, py: Python<'_>, variant: Option<&str>) -> PyResult<RunResult> {
        guard(|| {
            let scenario = self.file.resolve(variant).py()?;
            let out = py.detach(|| runs_suite::run(&scenario)).py()?;
            let summary = out.summary.to_json();
            let traj = out.trajectory;
            let samples = &traj.samples;
            Ok(RunResult {
                summary,
                n: traj.n,
                m: traj.m,
                t: samples.iter().map(|s| s.t).collect(),
                q: traj.q.clone(),
                x: traj.x.clone(),
                xd: traj.xd.clone(),
                clearance: samples.iter().map(|s| s.observation.clearance.unwrap_or(f64::NAN)).collect(),
                iterations: samples.iter().map(|s| s.report.map_or(0, |r| r.iterations as i64)).collect(),
                status: samples
                    .iter()
                    .map(|s| s.status().map_or("start", |st| st.name()).to_string())
                    .collect(),
                limited: samples.iter().map(|s| s.limited.label()).collect(),
            })
        })
    }

    fn __repr__(&self) -> String {
        format!("Scenario('{}', variants={:?})", self.file.name, self.file.variant_names())
    }
}

/// What one scenario run recorded: ``K + 1`` samples (``k = 0`` is the start ``q0``, not solved).
///
/// * ``summary``: dict, the fields of ``summary.json`` (``elude run`` writes the same);
/// * ``t`` (K+1,) [s]; ``q`` (K+1, n) [rad or m];
/// * ``xd``, ``x`` (K+1, m): desired and reached tip coordinates, ``m`` = 2 (planar: x, y), 3
///   (position) or 6 (pose: position [m], then the rotation vector [rad], continuous along the run);
/// * ``clearance`` (K+1,) [m]: exact distance between the arm's link capsules and the obstacles
///   (negative: penetration; ``nan`` without an obstacle with an exact shape);
/// * ``iterations`` (K+1,) int: corrections of the solve (0 at k = 0);
/// * ``status``: list of K+1 strings (``"start"``, then ``converged``, ``lagging``, …);
/// * ``limited``: list of K+1 strings, the limits that acted, joined by ``+`` (empty when none).
#[pyclass(module = "elude", name = "Result", frozen)]
pub struct RunResult {
    summary: String,
    n: usize,
    m: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    x: Vec<f64>,
    xd: Vec<f64>,
    clearance: Vec<f64>,
    iterations: Vec<i64>,
    status: Vec<String>,
    limited: Vec<String>,
}

fn rows<'py>(py: Python<'py>, v: &[f64], cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = PyArray1::from_slice(py, v);
    a.reshape([v.len() / cols.max(1), cols])
}

#[pymethods]
impl RunResult {
    /// The fields of ``summary.json`` as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.summary,))
    }

    /// Sample times [s], shape (K+1,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.t)
    }

    /// Joint vectors, shape (K+1, n).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.q, self.n)
    }

    /// Reached tip coordinates, shape (K+1, m).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.x, self.m)
    }

    /// Desired tip coordinates, shape (K+1, m).
    #[getter]
    fn xd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.xd, self.m)
    }

    /// Exact clearance [m], shape (K+1,), ``nan`` where not measured.
    #[getter]
    fn clearance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.clearance)
    }

    /// Corrections per sample, shape (K+1,), int64.
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_slice(py, &self.iterations)
    }

    /// Status per sample (``"start"`` at k = 0).
    #[getter]
    fn status(&self) -> Vec<String> {
        self.status.clone()
    }

    /// Limits that acted per sample (``""`` when none).
    #[getter]
    fn limited(&self) -> Vec<String> {
        self.limited.clone()
    }

    fn __repr__(&self) -> String {
        format!("Result({} samples, n={}, m={})", self.t.len(), self.n, self.m)
    }
}

/// The built-in scenarios (the reference suite of ``elude suite``), in suite order. Scenarios whose
/// robot file is absent (``missing_robot``) are listed but cannot run.
#[pyfunction]
pub fn suite() -> PyResult<Vec<Scenario>> {
    guard(|| Ok(runs_suite::builtins().py()?.into_iter().map(|file| Scenario { file }).collect()))
}
