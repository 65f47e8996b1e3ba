//! `exo.campaign`: the Monte-Carlo campaign of `exo-sim campaign` (`exo_sim::campaign`), on the
//! local cores (rayon) or on Ray, with the GIL released while Rust runs; returns the
//! `campaign.json` content. `exo.campaign_cases`: runs of a campaign by index, what a Ray task
//! calls.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use exo_sim::campaign::{run_cases, Backend, Config, Local};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::data::root_or_nominal;
use crate::errors::{panic_message, SimulationError};
use crate::ray_backend::RayBackend;

/// Runs a campaign into the directory ``out`` as ``exo-sim campaign``: ``runs`` runs drawn from
/// the TOML ``config`` (a path; default the device's designed range) by the campaign's
/// ``seed``, each on its sampled user's own model, on ``backend``: ``"rayon"`` (``jobs``
/// threads, 0: one per core) or ``"ray"`` (chunks of runs as Ray tasks on the instance at
/// ``address``: ``None`` the process's own or a new local one, or ``"ray://host:port"``; a task
/// whose worker dies is retried 3 times, then its runs are ``error`` rows); ``root``: the data
/// (default the nominal set shipped with exo). The journal in ``out`` is resumed: finished runs
/// are not run again. Writes ``config.toml``, ``runs.jsonl``, ``runs.parquet``,
/// ``campaign.json`` and ``REPORT.md`` with its PNGs; returns the ``campaign.json`` content.
/// ValueError for a bad config (naming its key and value), an unknown backend or a journal of
/// another campaign.
#[pyfunction]
#[pyo3(signature = (out, *, config = None, runs = 1000, seed = 1, jobs = 0, root = None, backend = "rayon", address = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn campaign(
    py: Python<'_>,
    out: PathBuf,
    config: Option<PathBuf>,
    runs: u64,
    seed: u64,
    jobs: usize,
    root: Option<PathBuf>,
    backend: &str,
    address: Option<String>,
) -> PyResult<Py<PyAny>> {
    let workers: Box<dyn Backend + Send + Sync> = match backend {
        "rayon" => Box::new(Local { jobs }),
        "ray" => Box::new(RayBackend { address, root: root.clone() }),
        other => return Err(PyValueError::new_err(format!("backend {other:?}: expected \"rayon\" or \"ray\""))),
    };
    let root = root_or_nominal(root)?;
    let text = py.detach(move || {
        let work = || -> Result<String, String> {
            let summary = exo_sim::campaign::campaign_on(
                &root,
                &out,
                config.as_deref(),
                runs,
                seed,
                workers.as_ref(),
                &|_, _| {},
            )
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

/// Runs ``indices`` of the campaign of the TOML text ``config_text`` seeded ``seed`` (what a Ray
/// task of ``exo.campaign(backend="ray")`` calls), on the data at ``root`` (default the nominal
/// set shipped with exo), the GIL released; returns each run's journal line (JSON), in the order
/// given. A run that fails is an ``error`` row; ValueError for a bad config, exo.SimulationError
/// where the runs could not start (or a panic).
#[pyfunction]
#[pyo3(signature = (config_text, seed, indices, *, root = None))]
pub(crate) fn campaign_cases(
    py: Python<'_>,
    config_text: &str,
    seed: u64,
    indices: Vec<u64>,
    root: Option<PathBuf>,
) -> PyResult<Vec<String>> {
    let root = root_or_nominal(root)?;
    let config =
        Config::parse(config_text, Path::new("config.toml")).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let text = py.detach(move || {
        let scratch = std::env::temp_dir().join(format!("exo-campaign-{}", std::process::id()));
        let work = || -> Result<Vec<String>, String> {
            let rows = run_cases(&root, &scratch, &config, seed, &indices).map_err(|e| e.to_string())?;
            rows.iter().map(|r| serde_json::to_string(r).map_err(|e| e.to_string())).collect()
        };
        catch_unwind(AssertUnwindSafe(work))
            .unwrap_or_else(|payload| Err(format!("internal error (a panic): {}", panic_message(payload.as_ref()))))
    });
    text.map_err(SimulationError::new_err)
}
