//! `exo.campaign`: the Monte-Carlo campaign of `exo-sim campaign` (`exo_sim::campaign`), on the
//! local cores with the GIL released; returns the `campaign.json` content.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::data::root_or_nominal;
use crate::errors::{panic_message, SimulationError};

/// Runs a campaign into the directory ``out`` as ``exo-sim campaign``: ``runs`` runs drawn from
/// the TOML ``config`` (a path; default the device's designed range) by the campaign's
/// ``seed``, on ``jobs`` threads (0: one per core), each on its sampled user's own model;
/// ``root``: the data (default the nominal set shipped with exo). The journal in ``out`` is
/// resumed: finished runs are not run again. Writes ``config.toml``, ``runs.jsonl``,
/// ``campaign.json`` and ``REPORT.md``; returns the ``campaign.json`` content. ValueError for a
/// bad config (naming its key and value) or a journal of another campaign.
#[pyfunction]
#[pyo3(signature = (out, *, config = None, runs = 1000, seed = 1, jobs = 0, root = None))]
pub(crate) fn campaign(
    py: Python<'_>,
    out: PathBuf,
    config: Option<PathBuf>,
    runs: u64,
    seed: u64,
    jobs: usize,
    root: Option<PathBuf>,
) -> PyResult<Py<PyAny>> {
    let root = root_or_nominal(root)?;
    let text = py.detach(move || {
        let work = || -> Result<String, String> {
            let summary = exo_sim::campaign::campaign(&root, &out, config.as_deref(), runs, seed, jobs, &|_, _| {})
                .map_err(|e| e.to_string())?;
            serde_json::to_string(&summary).map_err(|e| e.to_string())
        };
        catch_unwind(AssertUnwindSafe(work))
            .unwrap_or_else(|payload| Err(format!("internal error (a panic): {}", panic_message(payload.as_ref()))))
    });
    let text = text.map_err(|e| {
        if e.starts_with("campaign config") || e.starts_with("campaign journal") {
            PyValueError::new_err(e)
        } else {
            SimulationError::new_err(e)
        }
    })?;
    let json = py.import("json")?;
    Ok(json.call_method1("loads", (text,))?.unbind())
}
