//! The `elude` Python package's compiled module, `elude._elude` (PyO3 + numpy, abi3 for CPython
//! ≥ 3.9): robots and kinematics ([`robot`]), scenarios and the suite ([`scenario`]), the per-tick
//! controller ([`controller`]) and terms written in Python ([`term`]). Errors: see [`errors`].

mod controller;
mod convert;
mod errors;
mod ik;
mod robot;
mod scenario;
mod term;

use pyo3::prelude::*;

/// elude: real-time path tracking for redundant robot arms with whole-body obstacle avoidance.
///
/// Robot (URDF chains, FK, Jacobians), Controller (the per-tick controller with joint limits and
/// obstacle avoidance), PythonTerm (objective terms written in Python), Scenario / Result / suite
/// (scenario files run as by ``elude run``), ik (one-shot inverse kinematics). Arrays are float64 numpy arrays; lengths in metres,
/// angles in radians, times in seconds.
#[pymodule]
fn _elude(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::Robot>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<scenario::RunResult>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::Output>()?;
    m.add_class::<term::PythonTerm>()?;
    m.add_function(wrap_pyfunction!(scenario::suite, m)?)?;
    m.add_class::<ik::IkSolution>()?;
    m.add_function(wrap_pyfunction!(ik::ik, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
