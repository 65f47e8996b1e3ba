//! The animations of `SimulationResult.animate` and `Motion.animate`, in one place: the path
//! checked (a `.gif`), the drawing done with the GIL released (a panic becomes
//! `exo.SimulationError`), the errors converted, what was made returned as a dict.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use exo_sim::outputs::animation::Animation;
use exo_sim::outputs::WriteError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{panic_message, write_err, SimulationError};

/// Writes an animation to `path` by `write`, the GIL released; returns `{"path", "frames",
/// "width", "height", "fps"}`. A path not ending in `.gif` is a ValueError, a missing
/// directory FileNotFoundError.
pub(crate) fn animate<'py>(
    py: Python<'py>,
    path: PathBuf,
    write: impl FnOnce(&Path) -> Result<Animation, WriteError> + Send,
) -> PyResult<Bound<'py, PyDict>> {
    let is_gif = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    if !is_gif {
        return Err(PyValueError::new_err(format!(
            "{}: an animation is a GIF: the path must end in .gif",
            path.display()
        )));
    }
    let target = path.clone();
    let made = py
        .detach(move || catch_unwind(AssertUnwindSafe(|| write(&target))).map_err(|p| panic_message(p.as_ref())))
        .map_err(|m| SimulationError::new_err(format!("internal error (a panic): {m}")))?
        .map_err(write_err)?;
    let d = PyDict::new(py);
    d.set_item("path", path.display().to_string())?;
    d.set_item("frames", made.frames)?;
    d.set_item("width", made.size.0)?;
    d.set_item("height", made.size.1)?;
    d.set_item("fps", exo_sim::outputs::animation::FPS)?;
    Ok(d)
}
