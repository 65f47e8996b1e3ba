//! Runs a campaign: the cases left to run on a [`Backend`] (the local cores by default), each
//! finished row journalled at once, resumed from the journal after an interruption.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use sha2::{Digest, Sha256};

use super::{error_row, Backend, Config, Header, Journal, JournalError, Row, BUILD_ID, JOURNAL_VERSION};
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
    /// The backend (a row it should not have given, or its own failure).
    #[error("campaign backend: {0}")]
    Backend(String),
}

/// The journal's file name in the output directory.
pub const JOURNAL_FILE: &str = "runs.jsonl";

/// Runs the campaign `options` of the repository at `root` into `out` (the journal, the users'
/// models while they run), the pending runs on `backend`, calling `progress(done, total)` after
/// each run: the journal is opened (resumed) here, each row the backend finishes is journalled at
/// once, and the rows come back by index.
pub fn run(
    root: &Path,
    out: &Path,
    options: &CampaignOptions,
    backend: &dyn Backend,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Campaign, CampaignError> {
    let start = Instant::now();
    let users = out.join("users");
    std::fs::create_dir_all(&users).map_err(|source| CampaignError::Io { path: users.clone(), source })?;
    let header = Header {
        journal: JOURNAL_VERSION,
        seed: options.seed,
        config_sha256: Sha256::digest(options.config_text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect(),
        build: BUILD_ID.to_string(),
    };
    let (journal, done) = Journal::open(&out.join(JOURNAL_FILE), &header)?;
    let finished: BTreeSet<u64> = done.iter().map(|r| r.case.index).collect();
    let pending: Vec<u64> = (0..options.runs).filter(|i| !finished.contains(i)).collect();
    let left = Mutex::new(pending.iter().copied().collect::<BTreeSet<u64>>());
    let journal = Mutex::new(journal);
    let fresh = Mutex::new(Vec::with_capacity(pending.len()));
    let count = AtomicU64::new(finished.len() as u64);
    progress(count.load(Ordering::Relaxed), options.runs);
    let sink = |row: Row| -> Result<(), CampaignError> {
        let lost = || CampaignError::Threads("a worker panicked".into());
        if !left.lock().map_err(|_| lost())?.remove(&row.case.index) {
            return Err(CampaignError::Backend(format!("run {}: not a pending run, or given twice", row.case.index)));
        }
        journal.lock().map_err(|_| lost())?.append(&row)?;
        fresh.lock().map_err(|_| lost())?.push(row);
        progress(count.fetch_add(1, Ordering::Relaxed) + 1, options.runs);
        Ok(())
    };
    let threads = backend.run(root, &users, options, &pending, &sink)?;
    // A run the backend never returned is an `error` row, never dropped.
    let missing: Vec<u64> =
        left.lock().map_err(|_| CampaignError::Threads("a worker panicked".into()))?.iter().copied().collect();
    for index in missing {
        sink(error_row(&options.config, options.seed, index, "the backend returned no row".into()))?;
    }
    let fresh = fresh.into_inner().map_err(|_| CampaignError::Threads("a worker panicked".into()))?;
    let ran = fresh.len() as u64;
    let mut rows: Vec<Row> = done.into_iter().filter(|r| r.case.index < options.runs).chain(fresh).collect();
    rows.sort_by_key(|r| r.case.index);
    Ok(Campaign { rows, ran, threads, wall_s: start.elapsed().as_secs_f64() })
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
