//! `exo.export_image`: a motion and its model as the firmware image of `exo-sim export-image`
//! (`exo_sim::image_export`), written to a file; returns its sizes as a dict.

use std::path::PathBuf;

use exo_sim::image_export::{export, ExportError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::data::root_or_nominal;
use crate::errors::{io_err, motion_err, urdf_err};

/// Writes the firmware image of the motion file ``motion`` (its model: the URDF its meta names
/// under ``root``, default the nominal data set shipped with exo, checked by hash) to ``out``.
/// Returns ``{"bytes", "model_bytes", "motion_bytes", "domains", "knots"}``. Raises
/// FileNotFoundError for a missing file, exo.MotionError for a bad motion, ValueError for a
/// model or outputs the image cannot hold.
#[pyfunction]
#[pyo3(signature = (motion, out, *, root = None))]
pub(crate) fn export_image(
    py: Python<'_>,
    motion: PathBuf,
    out: PathBuf,
    root: Option<PathBuf>,
) -> PyResult<Py<PyAny>> {
    let root = root_or_nominal(root)?;
    let summary = py.detach(|| export(&root, &motion, &out)).map_err(|e| match e {
        ExportError::Motion(m) => motion_err(m),
        ExportError::Urdf { source, .. } => urdf_err(source),
        ExportError::Io { ref source, .. } => io_err(source.kind(), e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    })?;
    let d = PyDict::new(py);
    d.set_item("bytes", summary.bytes)?;
    d.set_item("model_bytes", summary.model_bytes)?;
    d.set_item("motion_bytes", summary.motion_bytes)?;
    d.set_item("domains", summary.domains)?;
    d.set_item("knots", summary.knots)?;
    Ok(d.into_any().unbind())
}
