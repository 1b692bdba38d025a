//! `elude.ik`: the library's one-shot inverse kinematics ([`elude::inverse::ik::Ik`]) on numpy
//! arrays. Target in the base frame: position [m], rotation (3 × 3) for a pose target.

use std::time::Duration;

use elude::inverse::ik::{Budget, Ik, IkSettings, mid_range};
use elude::inverse::task::{Target, Task};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::{mat3, vec3, vector};
use crate::errors::{IntoPy, guard, value_error};
use crate::robot::Robot;

/// What ``ik`` found: ``q`` (n,), ``solved`` (bool), ``status`` (``solved`` or ``not_found``: then
/// ``q`` is the best configuration met, within the limits), ``position_error`` [m],
/// ``orientation_error`` [rad], ``attempts``, ``iterations``, ``elapsed_ms``.
#[pyclass(module = "elude", frozen)]
pub struct IkSolution {
    q: Vec<f64>,
    /// Whether a configuration within the limits reaches the target to the tolerance.
    #[pyo3(get)]
    solved: bool,
    /// ``solved`` or ``not_found``.
    #[pyo3(get)]
    status: &'static str,
    /// Position error of ``q`` [m].
    #[pyo3(get)]
    position_error: f64,
    /// Orientation error of ``q`` [rad] (0 for a position target).
    #[pyo3(get)]
    orientation_error: f64,
    /// Attempts made (the first from the seed, then random restarts).
    #[pyo3(get)]
    attempts: usize,
    /// Iterations over all attempts.
    #[pyo3(get)]
    iterations: usize,
    /// Wall time of the solve [ms].
    #[pyo3(get)]
    elapsed_ms: f64,
}

#[pymethods]
impl IkSolution {
    /// The configuration, shape (n,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q)
    }

    fn __repr__(&self) -> String {
        format!(
            "IkSolution(status='{}', position_error={:.2e}, orientation_error={:.2e}, attempts={})",
            self.status, self.position_error, self.orientation_error, self.attempts
        )
    }
}

/// One-shot inverse kinematics: a configuration within the joint limits whose tip reaches
/// ``position`` (3,) [m] and, when given, ``rotation`` (3, 3) (a pose target; else a position
/// target), to ``tolerance`` [m and rad], starting from ``seed`` (n,) (default: the middle of the
/// joint ranges) and restarting from random configurations until ``timeout_ms`` [ms] has passed.
/// Returns an ``IkSolution``; not finding one is ``solved == False``, not an exception. Bad input
/// (shapes, non-finite values, a rotation that is not one, a non-positive timeout or tolerance)
/// raises ``ValueError``. The interpreter lock is released during the solve.
#[pyfunction]
#[pyo3(signature = (robot, position, rotation=None, seed=None, timeout_ms=5.0, tolerance=1e-5))]
pub fn ik(
    py: Python<'_>,
    robot: PyRef<'_, Robot>,
    position: &Bound<'_, PyAny>,
    rotation: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    timeout_ms: f64,
    tolerance: f64,
) -> PyResult<IkSolution> {
    guard(|| {
        let chain = &robot.chain;
        let position = vec3(position, "position")?;
        let (task, rotation) = match rotation {
            Some(r) => (Task::Pose, mat3(r, "rotation")?),
            None => (Task::Position, elude::scalar::IDENTITY),
        };
        let seed = match seed {
            Some(s) => vector(s, "seed", chain.dof())?,
            None => mid_range(chain),
        };
        if !(timeout_ms > 0.0 && timeout_ms.is_finite()) {
            return Err(value_error(format!("timeout_ms = {timeout_ms}: a finite time > 0 [ms]")));
        }
        let settings = IkSettings {
            tolerance_position: tolerance,
            tolerance_orientation: tolerance,
            budget: Budget::time(Duration::from_secs_f64(timeout_ms / 1e3)),
            ..IkSettings::default()
        };
        let mut solver = Ik::new(chain, task, settings).py()?;
        let target = Target { position, rotation };
        let result = py.detach(|| solver.solve(&target, &seed)).py()?;
        Ok(IkSolution {
            q: solver.solution().to_vec(),
            solved: result.solved(),
            status: result.status.name(),
            position_error: result.position_error,
            orientation_error: result.orientation_error,
            attempts: result.attempts,
            iterations: result.iterations,
            elapsed_ms: result.elapsed.as_secs_f64() * 1e3,
        })
    })
}
