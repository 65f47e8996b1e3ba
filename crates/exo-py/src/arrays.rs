//! numpy in and out: array-likes checked into fixed-size Rust arrays (ValueError naming the
//! argument on a wrong shape or a NaN), and rows of Rust data as 1-D / 2-D numpy arrays.

use numpy::ndarray::{Array1, Array2};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// Any array-like of floats (list, tuple, numpy array of any float or int dtype).
pub(crate) type ArrayLike<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// Copies an array-like of exactly `N` values into `[f64; N]`, or raises ValueError naming
/// `arg`. `shape`: `None` asks for shape `(N,)`; `Some("(2, 4) or (8,)")` takes any shape with
/// `N` entries (C order) and names the shapes expected in the message. NaN passes (see
/// [`finite`]).
pub(crate) fn fixed<const N: usize>(arg: &str, x: &ArrayLike<'_>, shape: Option<&str>) -> PyResult<[f64; N]> {
    let a = x.as_array();
    if a.len() != N || (shape.is_none() && a.ndim() != 1) {
        let want = shape.map_or(format!("({N},)"), str::to_string);
        return Err(PyValueError::new_err(format!("{arg} must have shape {want}, got {:?}", a.shape())));
    }
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(a.iter()) {
        *o = *v;
    }
    Ok(out)
}

/// As [`fixed`] with shape `(N,)`, and every value finite.
pub(crate) fn finite<const N: usize>(arg: &str, x: &ArrayLike<'_>) -> PyResult<[f64; N]> {
    let out = fixed::<N>(arg, x, None)?;
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("{arg} has a NaN or infinite entry at index {i}")));
    }
    Ok(out)
}

/// A 1-D float array of the values.
pub(crate) fn array1<'py>(py: Python<'py>, v: impl IntoIterator<Item = f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from_iter(v).into_pyarray(py)
}

/// A 1-D integer array of the values.
pub(crate) fn array1_i64<'py>(py: Python<'py>, v: impl IntoIterator<Item = i64>) -> Bound<'py, PyArray1<i64>> {
    Array1::from_iter(v).into_pyarray(py)
}

/// A 1-D bool array of the values.
pub(crate) fn array1_bool<'py>(py: Python<'py>, v: impl IntoIterator<Item = bool>) -> Bound<'py, PyArray1<bool>> {
    Array1::from_iter(v).into_pyarray(py)
}

/// A 2-D float array (rows, `ncols`) of rows that each hold at least `ncols` values (the first
/// `ncols` are taken).
pub(crate) fn array2<'py, R: AsRef<[f64]>>(
    py: Python<'py>,
    rows: impl IntoIterator<Item = R>,
    ncols: usize,
) -> Bound<'py, PyArray2<f64>> {
    let mut flat = Vec::new();
    let mut n = 0;
    for r in rows {
        let r = r.as_ref();
        flat.extend((0..ncols).map(|k| r.get(k).copied().unwrap_or(f64::NAN)));
        n += 1;
    }
    // The length is n * ncols by construction.
    match Array2::from_shape_vec((n, ncols), flat) {
        Ok(a) => a.into_pyarray(py),
        Err(_) => Array2::zeros((0, ncols)).into_pyarray(py),
    }
}

/// A numpy array of strings (dtype `<U..`) of the names.
pub(crate) fn str_array<'py>(
    py: Python<'py>,
    names: impl IntoIterator<Item = &'static str>,
) -> PyResult<Bound<'py, PyAny>> {
    let list = PyList::new(py, names)?;
    py.import("numpy")?.call_method1("array", (list, "U"))
}
