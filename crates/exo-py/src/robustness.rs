//! `exo.robustness`: the robustness study of `exo-sim robustness` (`exo_sim::robustness`),
//! returning the content of its `robustness.json` as a dict. The GIL is released while it runs.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use exo_sim::robustness::{cases::Selection, run, StudyOptions};
use exo_sim::scenario::MotionChoice;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::data::root_or_nominal;
use crate::errors::{panic_message, SimulationError};

/// The robustness study (Sections VI-C, VII, VIII of the paper), as ``exo-sim robustness``:
/// ``motions`` (names, default both), ``reduced`` (a few cases per table), ``jobs`` (worker
/// threads, 0: one per core), ``out`` (a directory to write ``robustness.json``, ``REPORT.md``,
/// the plots and the animations of the ``worst`` worst failed cases into, optional; ``worst``
/// default 3, each re-run at full fidelity), ``root`` (the data; default the nominal set shipped
/// with exo). Returns the ``robustness.json`` content (fields: the README's "Robustness study").
#[pyfunction]
#[pyo3(signature = (motions = None, *, reduced = false, jobs = 0, out = None, root = None, worst = exo_sim::robustness::worst::WORST))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn robustness(
    py: Python<'_>,
    motions: Option<Vec<String>>,
    reduced: bool,
    jobs: usize,
    out: Option<PathBuf>,
    root: Option<PathBuf>,
    worst: usize,
) -> PyResult<Py<PyAny>> {
    let mut options = StudyOptions {
        selection: if reduced { Selection::Reduced } else { Selection::Full },
        jobs,
        worst,
        ..StudyOptions::default()
    };
    if let Some(names) = motions {
        if names.is_empty() {
            return Err(PyValueError::new_err("motions: give at least one motion"));
        }
        options.motions = names
            .iter()
            .map(|n| MotionChoice::parse(n).map_err(|e| PyValueError::new_err(e.to_string())))
            .collect::<PyResult<_>>()?;
    }
    let root = root_or_nominal(root)?;
    let text = py.detach(move || {
        let work = || -> Result<String, String> {
            let study = run(&root, &options, &|_, _| {}).map_err(|e| e.to_string())?;
            if let Some(dir) = &out {
                study.write(dir, &root).map_err(|e| e.to_string())?;
            }
            serde_json::to_string(&exo_sim::robustness::analysis::json(&study)).map_err(|e| e.to_string())
        };
        catch_unwind(AssertUnwindSafe(work))
            .unwrap_or_else(|payload| Err(format!("internal error (a panic): {}", panic_message(payload.as_ref()))))
    });
    let text = text.map_err(SimulationError::new_err)?;
    let json = py.import("json")?;
    Ok(json.call_method1("loads", (text,))?.unbind())
}
