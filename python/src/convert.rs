//! Conversions of Python inputs: numpy arrays of float64 are read in place; any other array-like
//! (lists, tuples, integer arrays) goes through `numpy.asarray(x, dtype=float64)`. Sizes are checked
//! with the library's [`elude::Error::Dimension`] message; values are checked finite where the
//! library requires it (joint vectors, poses).

use numpy::{PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{to_py, value_error};

/// `(position (3,), rotation (3, 3))`.
pub type PoseArrays<'py> = (Bound<'py, numpy::PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// `(lower, upper, velocity)` limits, each `(n,)`.
pub type LimitArrays<'py> =
    (Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>);

/// An array's values in C order and its shape.
pub struct Floats {
    /// The values, row-major.
    pub data: Vec<f64>,
    /// The shape.
    pub shape: Vec<usize>,
}

/// The values of a float64 array in C order, copied (C-contiguous arrays in one copy, without
/// numpy's borrow tracking: the inputs of a tick are a few numbers; any other layout, Fortran order
/// included, element by element in C order).
fn copy(a: &Bound<'_, PyArrayDyn<f64>>) -> Floats {
    let shape = a.shape().to_vec();
    // `to_vec` also copies a Fortran-ordered array (a transposed matrix) as it lies in memory.
    let data = match a.to_vec() {
        Ok(v) if a.is_c_contiguous() => v,
        _ => a.readonly().as_array().iter().copied().collect(),
    };
    Floats { data, shape }
}

/// `obj` (a float64 array, or any array-like through `numpy.ascontiguousarray`) as values and shape.
pub fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Floats> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(copy(a));
    }
    let arr = asarray(obj, what)?;
    let a =
        arr.cast::<PyArrayDyn<f64>>().map_err(|_| value_error(format!("{what}: not an array of numbers")))?;
    Ok(copy(a))
}

/// `obj` as a 2-D float64 array (read-only view; for large inputs).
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

/// The values of a 1-D array.
pub fn vector_any(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let f = floats(obj, what)?;
    if f.shape.len() != 1 {
        return Err(value_error(format!("{what}: expected a 1-D array, got shape {:?}", f.shape)));
    }
    Ok(f.data)
}

/// A vector of `n` numbers.
pub fn vector(obj: &Bound<'_, PyAny>, what: &'static str, n: usize) -> PyResult<Vec<f64>> {
    let v = vector_any(obj, what)?;
    if v.len() != n {
        return Err(to_py(elude::Error::Dimension { what, expected: n, got: v.len() }));
    }
    Ok(v)
}

/// A 3-vector, finite.
pub fn vec3(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<[f64; 3]> {
    let v = vector(obj, what, 3)?;
    let out = [v[0], v[1], v[2]];
    finite(what, &out)?;
    Ok(out)
}

/// A 3×3 matrix from row-major values.
pub fn rows3(f: &Floats, what: &str) -> PyResult<[[f64; 3]; 3]> {
    if f.shape != [3, 3] {
        return Err(value_error(format!("{what}: expected shape (3, 3), got {:?}", f.shape)));
    }
    let d = &f.data;
    Ok([[d[0], d[1], d[2]], [d[3], d[4], d[5]], [d[6], d[7], d[8]]])
}

/// A 3×3 matrix, rows first, finite.
pub fn mat3(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<[[f64; 3]; 3]> {
    let out = rows3(&floats(obj, what)?, what)?;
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
