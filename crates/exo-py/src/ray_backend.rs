//! The Ray backend of `exo.campaign(..., backend="ray")`: an `exo_sim::campaign::Backend` whose
//! pending runs go, in chunks, to Ray tasks that call the wheel's `exo.campaign_cases` (the Rust
//! run of one case, `exo_sim::campaign::run_case`). The journal, the resume and the output files
//! stay in `exo_sim::campaign::campaign_on`, as for the local cores, so both write the same
//! rows. The Python half (`ray_driver.py`) only submits and collects; a chunk whose task died
//! after [`RAY_RETRIES`] retries becomes an `error` row for each of its runs.

use std::ffi::CString;
use std::path::{Path, PathBuf};

use exo_sim::campaign::{error_row, Backend, CampaignError, CampaignOptions, Row, RowSink};
use pyo3::prelude::*;

/// Retries of a Ray task whose worker died, before its runs are `error` rows.
pub const RAY_RETRIES: u32 = 3;
/// Most runs a Ray task takes (fewer where the runs would not give each CPU four chunks).
const MAX_CHUNK: usize = 16;

/// Ray as a campaign backend.
#[derive(Debug, Clone)]
pub(crate) struct RayBackend {
    /// `ray://host:port`, `auto`, or `None` (the process's Ray instance, else a new local one).
    pub(crate) address: Option<String>,
    /// The data root the workers use (`None`: the nominal data of their own wheel).
    pub(crate) root: Option<PathBuf>,
}

/// Runs a chunk a Ray task: about four chunks a CPU, at most [`MAX_CHUNK`] runs each.
fn chunk_size(runs: usize, cpus: usize) -> usize {
    runs.div_ceil(4 * cpus.max(1)).clamp(1, MAX_CHUNK)
}

/// The driver module, made from its source on each use.
fn driver(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    let code = CString::new(include_str!("ray_driver.py"))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    PyModule::from_code(py, &code, c"exo_ray_driver.py", c"exo_ray_driver")
}

impl Backend for RayBackend {
    fn run(
        &self,
        _root: &Path,
        _scratch: &Path,
        options: &CampaignOptions,
        pending: &[u64],
        done: &RowSink<'_>,
    ) -> Result<usize, CampaignError> {
        if pending.is_empty() {
            return Ok(0);
        }
        let ray = |e: PyErr| CampaignError::Backend(format!("ray: {e}"));
        Python::attach(|py| -> Result<usize, CampaignError> {
            let driver = driver(py).map_err(ray)?;
            let result = run_chunks(&driver, self, options, pending, done);
            // The instance `start` made is shut down however the runs ended.
            let stopped = driver.call_method0("stop").map_err(ray);
            let cpus = result?;
            stopped?;
            Ok(cpus)
        })
    }
}

/// Starts (or joins) Ray, sends `pending` in chunks and journals each chunk's rows as it comes.
fn run_chunks(
    driver: &Bound<'_, PyModule>,
    backend: &RayBackend,
    options: &CampaignOptions,
    pending: &[u64],
    done: &RowSink<'_>,
) -> Result<usize, CampaignError> {
    let ray = |e: PyErr| CampaignError::Backend(format!("ray: {e}"));
    let cpus: usize =
        driver.call_method1("start", (backend.address.clone(),)).and_then(|c| c.extract()).map_err(ray)?;
    let chunks: Vec<Vec<u64>> = pending.chunks(chunk_size(pending.len(), cpus)).map(<[u64]>::to_vec).collect();
    let root = backend.root.as_ref().map(|r| r.display().to_string());
    let args = (chunks, options.config_text.clone(), options.seed, root, RAY_RETRIES);
    let results = driver.call_method1("run", args).map_err(ray)?;
    for item in results.try_iter().map_err(ray)? {
        let (chunk, rows, error): (Vec<u64>, Option<Vec<String>>, Option<String>) =
            item.and_then(|i| i.extract()).map_err(ray)?;
        match rows {
            Some(rows) => {
                for text in rows {
                    let row: Row = serde_json::from_str(&text)
                        .map_err(|e| CampaignError::Backend(format!("a row from a Ray task: {e}")))?;
                    done(row)?;
                }
            }
            None => {
                let why = error.unwrap_or_default();
                for index in chunk {
                    let detail = format!("Ray task failed after {RAY_RETRIES} retries: {why}");
                    done(error_row(&options.config, options.seed, index, detail))?;
                }
            }
        }
    }
    Ok(cpus)
}
