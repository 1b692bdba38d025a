//! Conversions of Python inputs: numpy arrays of float64 are read in place; any other array-like
//! (lists, tuples, integer arrays) goes through `numpy.asarray(x, dtype=float64)`. Sizes are checked
//! with the library's [`elude::Error::Dimension`] message; values are checked finite where the
//! library requires it (joint vectors, poses).

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{to_py, value_error};

/// `obj` as a 1-D float64 array (read-only view).
pub fn array1<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        return Ok(a.readonly());
    }
    let arr = asarray(obj, what)?;
    let a =
        arr.cast_into::<PyArray1<f64>>().map_err(|_| value_error(format!("{what}: expected a 1-D array")))?;
    Ok(a.readonly())
}

/// `obj` as a 2-D float64 array (read-only view).
pub fn array2<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArray2<'py, f64>> {
    if let Ok(a) = obj.cast::<PyArray2<f64>>() {
        return Ok(a.readonly());
    }
    let arr = asarray(obj, what)?;
    let a =
        arr.cast_into::<PyArray2<f64>>().map_err(|_| value_error(format!("{what}: expected a 2-D array")))?;
    Ok(a.readonly())
}

fn asarray<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    let f64 = np.getattr("float64")?;
    np.call_method1("ascontiguousarray", (obj, f64))
        .map_err(|e| value_error(format!("{what}: not an array of numbers ({e})")))
}

/// A vector of `n` numbers.
pub fn vector(obj: &Bound<'_, PyAny>, what: &'static str, n: usize) -> PyResult<Vec<f64>> {
    let a = array1(obj, what)?;
    let got = a.len();
    if got != n {
        return Err(to_py(elude::Error::Dimension { what, expected: n, got }));
    }
    match a.as_slice() {
        Ok(s) => Ok(s.to_vec()),
        Err(_) => Ok(a.as_array().iter().copied().collect()),
    }
}

/// A 3-vector, finite.
pub fn vec3(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<[f64; 3]> {
    let a = array1(obj, what)?;
    let got = a.len();
    if got != 3 {
        return Err(to_py(elude::Error::Dimension { what, expected: 3, got }));
    }
    let v = a.as_array();
    let out = [v[0], v[1], v[2]];
    finite(what, &out)?;
    Ok(out)
}

/// A 3×3 matrix, rows first, finite.
pub fn mat3(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<[[f64; 3]; 3]> {
    let a = array2(obj, what)?;
    let shape = a.shape();
    if shape != [3, 3] {
        return Err(value_error(format!("{what}: expected shape (3, 3), got {shape:?}")));
    }
    let v = a.as_array();
    let out = [
        [v[(0, 0)], v[(0, 1)], v[(0, 2)]],
        [v[(1, 0)], v[(1, 1)], v[(1, 2)]],
        [v[(2, 0)], v[(2, 1)], v[(2, 2)]],
    ];
    finite(what, out.as_flattened())?;
    Ok(out)
}

/// Checks that every value is finite (the library's message).
pub fn finite(what: &str, values: &[f64]) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(to_py(elude::Error::parameter(format!("{what}[{i}]"), values[i], "a finite number"))),
    }
}

/// A Python object (dict, list, number, string) as a serde value, through `json.dumps`: the
/// scenario file's serde structures read it with their own field checks and messages.
pub fn from_python<T: serde::de::DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let json = obj.py().import("json")?;
    let text: String = json.call_method1("dumps", (obj,)).and_then(|t| t.extract()).map_err(|e| {
        value_error(format!("{what}: not made of dicts, lists, numbers, strings and booleans ({e})"))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| value_error(format!("{what}: {}", strip_position(&e.to_string()))))
}

/// serde_json's messages end with ` at line 1 column N`, which means nothing for a Python dict.
fn strip_position(message: &str) -> &str {
    match message.rfind(" at line ") {
        Some(i) => &message[..i],
        None => message,
    }
}
