//! How failures reach Python.
//!
//! * Every [`elude::Error`] (a bad file, scenario, name, parameter or array size) raises `ValueError`
//!   with the error's message, the same text the `elude` command-line program prints after `error:`.
//! * A Rust panic never crosses into Python: [`guard`] catches it and raises `RuntimeError`
//!   (`elude internal error: <panic message>`).
//! * An exception raised by a Python callable the library calls (a `PythonTerm`'s functions) is
//!   re-raised as it is, after the call that triggered it.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The Python exception for an elude error: `ValueError` with the CLI's message.
pub fn to_py(e: elude::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Runs `f`, turning a panic into `RuntimeError`.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(PyRuntimeError::new_err(format!("elude internal error: {message}")))
        }
    }
}

/// Shorthand: `Result<T, elude::Error>` into `PyResult<T>`.
pub trait IntoPy<T> {
    /// Maps the error with [`to_py`].
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for elude::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
