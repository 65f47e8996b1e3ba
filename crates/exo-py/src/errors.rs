//! Rust errors as Python exceptions, in one place: bad input is a `ValueError`; failures of
//! the computation itself derive from `exo.ExoError`.

use exo_dynamics::urdf::UrdfError;
use exo_dynamics::DynError;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(exo, ExoError, pyo3::exceptions::PyException, "Base class of exo's own errors.");
pyo3::create_exception!(exo, DynamicsError, ExoError, "A dynamics computation failed (e.g. singular inertia).");

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ExoError", m.py().get_type::<ExoError>())?;
    m.add("DynamicsError", m.py().get_type::<DynamicsError>())?;
    Ok(())
}

/// A dynamics error: wrong sizes are bad input, the rest a failed computation.
pub(crate) fn dyn_err(e: DynError) -> PyErr {
    match e {
        DynError::SizeMismatch { .. }
        | DynError::NonFinite { .. }
        | DynError::UnknownFrame { .. }
        | DynError::UnknownJoint { .. } => PyValueError::new_err(e.to_string()),
        _ => DynamicsError::new_err(e.to_string()),
    }
}

/// A URDF error: a missing file is `FileNotFoundError`, anything else `ValueError`.
pub(crate) fn urdf_err(e: UrdfError) -> PyErr {
    match &e {
        UrdfError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}
