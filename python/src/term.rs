//! `elude.PythonTerm`: an objective term written in Python, for prototyping.
//!
//! It becomes the library's [`FunctionTerm`]: the solver calls the Python functions on numpy copies of
//! `q`; derivatives not given are central finite differences of the value (`2n` calls for a gradient,
//! `2n² + 1` for a Hessian; see [`elude::inverse::objective::FunctionTerm`]). An exception raised by
//! one of the functions is kept, the term's value becomes `nan` for the rest of that solve, and the
//! exception is raised to the caller once the tick (or run) returns.

use std::sync::{Arc, Mutex};

use elude::inverse::objective::{FunctionTerm, GradientFn, HessianFn, ValueFn};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::floats;
use crate::errors::value_error;

/// The first exception raised by a term's Python functions, if any.
pub type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

/// An objective term written in Python: ``value(q) -> float`` [any unit], and optionally
/// ``gradient(q) -> (n,)`` and ``hessian(q) -> (n, n)``; ``q`` is a float64 array of shape ``(n,)``.
///
/// The controller minimises ``weight * value(q)`` in the null space of the task, together with the
/// other terms. Derivatives that are not given are computed by central finite differences
/// (``2n`` calls of ``value`` per gradient, ``2n² + 1`` per Hessian), which makes the term much
/// slower than a built-in one (each call crosses into Python): use it for prototyping, and give the
/// derivatives when they are known. The functions must be smooth and return finite values.
///
/// An exception raised inside one of the functions is re-raised by the ``Controller.step`` that
/// called it (the tick itself completes with the term's value ``nan`` and reports a non-converged
/// status).
#[pyclass(module = "elude", frozen)]
pub struct PythonTerm {
    value: Py<PyAny>,
    gradient: Option<Py<PyAny>>,
    hessian: Option<Py<PyAny>>,
    /// The term's weight in the objective.
    #[pyo3(get)]
    pub(crate) weight: f64,
    /// The term's name in reports.
    #[pyo3(get)]
    name: String,
}

fn callable(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Py<PyAny>> {
    if !obj.is_callable() {
        return Err(value_error(format!(
            "PythonTerm: {what} must be callable, got {}",
            obj.get_type().name()?
        )));
    }
    Ok(obj.clone().unbind())
}

fn record(slot: &ErrorSlot, e: PyErr) {
    let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
    if s.is_none() {
        *s = Some(e);
    }
}

fn failed(slot: &ErrorSlot) -> bool {
    slot.lock().unwrap_or_else(|p| p.into_inner()).is_some()
}

#[pymethods]
impl PythonTerm {
    /// ``value``: a callable ``q -> float``; ``gradient``: ``q -> array (n,)`` or ``None`` (finite
    /// differences); ``hessian``: ``q -> array (n, n)`` or ``None`` (finite differences);
    /// ``weight``: finite factor of the term in the objective; ``name``: for reports.
    #[new]
    #[pyo3(signature = (value, gradient=None, hessian=None, weight=1.0, name="python".to_string()))]
    fn new(
        value: &Bound<'_, PyAny>,
        gradient: Option<&Bound<'_, PyAny>>,
        hessian: Option<&Bound<'_, PyAny>>,
        weight: f64,
        name: String,
    ) -> PyResult<Self> {
        if !weight.is_finite() {
            return Err(value_error(format!("PythonTerm: weight = {weight}: a finite number")));
        }
        Ok(PythonTerm {
            value: callable(value, "value")?,
            gradient: gradient.map(|g| callable(g, "gradient")).transpose()?,
            hessian: hessian.map(|h| callable(h, "hessian")).transpose()?,
            weight,
            name,
        })
    }

    /// Whether the gradient is given (``False``: finite differences).
    #[getter]
    fn has_gradient(&self) -> bool {
        self.gradient.is_some()
    }

    /// Whether the Hessian is given (``False``: finite differences).
    #[getter]
    fn has_hessian(&self) -> bool {
        self.hessian.is_some()
    }

    fn __repr__(&self) -> String {
        format!(
            "PythonTerm('{}', weight={}, gradient={}, hessian={})",
            self.name,
            self.weight,
            if self.gradient.is_some() { "given" } else { "finite differences" },
            if self.hessian.is_some() { "given" } else { "finite differences" }
        )
    }
}

impl PythonTerm {
    /// The library term for a robot of `n` joints; exceptions go to `slot`.
    pub fn build(&self, py: Python<'_>, n: usize, slot: &ErrorSlot) -> elude::Result<FunctionTerm> {
        let f = self.value.clone_ref(py);
        let s = slot.clone();
        let value: ValueFn = Box::new(move |q: &[f64]| {
            if failed(&s) {
                return f64::NAN;
            }
            Python::attach(|py| {
                let r = f.bind(py).call1((PyArray1::from_slice(py, q),)).and_then(|v| v.extract::<f64>());
                r.unwrap_or_else(|e| {
                    record(&s, e);
                    f64::NAN
                })
            })
        });
        let gradient: Option<GradientFn> = self.gradient.as_ref().map(|g| {
            let (g, s) = (g.clone_ref(py), slot.clone());
            Box::new(move |q: &[f64], out: &mut [f64]| {
                let n = out.len();
                call_into(&g, &s, q, out, "gradient", &[n], || format!("({n},)"));
            }) as GradientFn
        });
        let hessian: Option<HessianFn> = self.hessian.as_ref().map(|h| {
            let (h, s) = (h.clone_ref(py), slot.clone());
            Box::new(move |q: &[f64], out: &mut [f64]| {
                let n = q.len();
                call_into(&h, &s, q, out, "hessian", &[n, n], || format!("({n}, {n})"));
            }) as HessianFn
        });
        FunctionTerm::new(self.name.clone(), n, value, gradient, hessian)
    }
}

/// Calls the user's `f(q)` and copies its array of shape `shape` into `out`; `out` is NaN when an
/// earlier call failed, when this one raises, or when the shape is wrong (the error, named
/// `PythonTerm <what>: expected shape <expected>, got …`, goes to the slot).
fn call_into(
    f: &Py<PyAny>,
    slot: &ErrorSlot,
    q: &[f64],
    out: &mut [f64],
    what: &str,
    shape: &[usize],
    expected: impl Fn() -> String,
) {
    out.fill(f64::NAN);
    if failed(slot) {
        return;
    }
    Python::attach(|py| {
        let r = (|| -> PyResult<()> {
            let v = f.bind(py).call1((PyArray1::from_slice(py, q),))?;
            let a = floats(&v, what)?;
            if a.shape != shape {
                return Err(value_error(format!(
                    "PythonTerm {what}: expected shape {}, got {:?}",
                    expected(),
                    a.shape
                )));
            }
            out.copy_from_slice(&a.data);
            Ok(())
        })();
        if let Err(e) = r {
            out.fill(f64::NAN);
            record(slot, e);
        }
    })
}
