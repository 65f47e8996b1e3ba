//! Runs a campaign: draws each case, simulates it on the local cores (rayon), journals each
//! finished row at once, and resumes from the journal after an interruption.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use exo_model::{generate_urdf, Parameters, UserSpec};
use rayon::prelude::*;
use serde_json::{Map, Value};
use sha2::{Digest, Sha256};

use super::{scenario, Case, Config, Header, Journal, JournalError, Row, JOURNAL_VERSION};
use crate::closed_loop::simulate;
use crate::metrics::summarize;
use crate::outcome::Outcome;

/// What a campaign runs.
#[derive(Debug, Clone)]
pub struct CampaignOptions {
    /// The config.
    pub config: Config,
    /// Its text (its hash names the campaign in the journal).
    pub config_text: String,
    /// Runs in all.
    pub runs: u64,
    /// The campaign's seed.
    pub seed: u64,
    /// Worker threads (0: one per core).
    pub jobs: usize,
}

/// A campaign's rows and how it ran.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Every row, by index (those resumed from the journal included).
    pub rows: Vec<Row>,
    /// Rows run by this call (the rest came from the journal).
    pub ran: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of this call, s.
    pub wall_s: f64,
}

/// Why a campaign could not run (a run that fails is an `error` row, not this).
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The journal.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// The model parameters.
    #[error("model parameters: {0}")]
    Parameters(String),
    /// The output directory.
    #[error("campaign output {}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The worker threads.
    #[error("campaign threads: {0}")]
    Threads(String),
}

/// The journal's file name in the output directory.
pub const JOURNAL_FILE: &str = "runs.jsonl";

/// Runs the campaign `options` of the repository at `root` into `out` (the journal, the users'
/// models while they run), calling `progress(done, total)` after each run.
pub fn run(
    root: &Path,
    out: &Path,
    options: &CampaignOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Campaign, CampaignError> {
    let start = Instant::now();
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CampaignError::Io { path, source }
    };
    let users = out.join("users");
    std::fs::create_dir_all(&users).map_err(io(&users))?;
    let header = Header {
        journal: JOURNAL_VERSION,
        seed: options.seed,
        config_sha256: Sha256::digest(options.config_text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect(),
    };
    let (journal, done) = Journal::open(&out.join(JOURNAL_FILE), &header)?;
    let finished: BTreeSet<u64> = done.iter().map(|r| r.case.index).collect();
    let pending: Vec<u64> = (0..options.runs).filter(|i| !finished.contains(i)).collect();
    let params = Parameters::bundled().map_err(|e| CampaignError::Parameters(e.to_string()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .map_err(|e| CampaignError::Threads(e.to_string()))?;
    let threads = pool.current_num_threads();
    let journal = Mutex::new(journal);
    let count = AtomicU64::new(finished.len() as u64);
    progress(count.load(Ordering::Relaxed), options.runs);
    let fresh: Result<Vec<Row>, CampaignError> = pool.install(|| {
        pending
            .par_iter()
            .map(|&index| {
                let row = one(root, &users, &params, options, index);
                journal.lock().map_err(|_| CampaignError::Threads("a worker panicked".into()))?.append(&row)?;
                progress(count.fetch_add(1, Ordering::Relaxed) + 1, options.runs);
                Ok(row)
            })
            .collect()
    });
    let fresh = fresh?;
    let ran = fresh.len() as u64;
    let mut rows: Vec<Row> = done.into_iter().filter(|r| r.case.index < options.runs).chain(fresh).collect();
    rows.sort_by_key(|r| r.case.index);
    Ok(Campaign { rows, ran, threads, wall_s: start.elapsed().as_secs_f64() })
}

/// Run `index`: its row, an `error` row where it could not be drawn, set up or judged.
fn one(root: &Path, users: &Path, params: &Parameters, options: &CampaignOptions, index: u64) -> Row {
    let error =
        |case: Case, detail: String| Row { case, outcome: Outcome::Error.name().into(), detail, metrics: Map::new() };
    let case = match Case::draw(&options.config, options.seed, index) {
        Ok(c) => c,
        Err(e) => return error(Case::nominal(index, 0), e.to_string()),
    };
    let urdf = users.join(format!("run_{index}.urdf"));
    let result = (|| -> Result<Row, String> {
        let text = generate_urdf(params, &UserSpec { mass_kg: case.user_mass_kg, height_m: case.user_height_m })
            .map_err(|e| e.to_string())?;
        std::fs::write(&urdf, text).map_err(|e| format!("{}: {e}", urdf.display()))?;
        let (scenario, settings) = scenario::scenario(params, &case, &urdf).map_err(|e| e.to_string())?;
        let run = simulate(root, &scenario, &settings, &mut |_| {}).map_err(|e| e.to_string())?;
        let model_file = root.join(&run.motion.meta.urdf.file);
        let model = exo_dynamics::Model::from_urdf_file(&model_file, exo_dynamics::urdf::Base::Floating)
            .map_err(|e| format!("{}: {e}", model_file.display()))?;
        let summary = summarize(&run, root, &model).map_err(|e| e.to_string())?;
        let detail = summary.failures.join("; ");
        let value = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
        let mut metrics = Map::new();
        flatten("", &value, &mut metrics);
        // The plant's model file is the run's temporary one; the case holds the user.
        metrics.remove("user");
        Ok(Row { case: case.clone(), outcome: summary.outcome.clone(), detail, metrics })
    })();
    // The model is re-made from the row's values; it is not kept.
    let _ = std::fs::remove_file(&urdf);
    result.unwrap_or_else(|detail| error(case, detail))
}

/// The scalars of `value` under dotted names (`violations.zmp_m`); lists are left out but for
/// the failures (one text).
fn flatten(prefix: &str, value: &Value, out: &mut Map<String, Value>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                flatten(&name, v, out);
            }
        }
        Value::Array(items) if prefix == "failures" => {
            let texts: Vec<&str> = items.iter().filter_map(Value::as_str).collect();
            out.insert(prefix.into(), Value::String(texts.join("; ")));
        }
        Value::Array(_) => {}
        v => {
            out.insert(prefix.into(), v.clone());
        }
    }
}

/// How many rows of each outcome.
pub fn outcome_counts(rows: &[Row]) -> BTreeMap<&'static str, u64> {
    let mut counts: BTreeMap<&'static str, u64> = Outcome::ALL.iter().map(|o| (o.name(), 0)).collect();
    for r in rows {
        let name = Outcome::from_name(&r.outcome).map_or("error", Outcome::name);
        *counts.entry(name).or_insert(0) += 1;
    }
    counts
}
