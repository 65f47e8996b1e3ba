//! Where a campaign's pending runs run: a [`Backend`] takes the indices left to run and hands
//! back each finished row as it comes; the journal, the resume and every output file stay with
//! the caller ([`run_on`](super::run_on)), the same for every backend. [`Local`] runs them on
//! this machine's cores (rayon); the wheel's Ray backend sends chunks of them to Ray tasks.

use std::path::Path;

use exo_model::Parameters;
use rayon::prelude::*;

use super::{run_case, CampaignError, CampaignOptions, Row};

/// Takes each finished row: the journal appends it, on disk when this returns.
pub type RowSink<'a> = dyn Fn(Row) -> Result<(), CampaignError> + Sync + 'a;

/// Runs a campaign's cases.
pub trait Backend {
    /// Runs the cases `pending` of the campaign `options` on the data at `root` (`scratch`: a
    /// directory for the runs' temporary files), passing each row to `done` as it finishes, an
    /// `error` row for a case that could not run; returns the workers it ran on.
    fn run(
        &self,
        root: &Path,
        scratch: &Path,
        options: &CampaignOptions,
        pending: &[u64],
        done: &RowSink<'_>,
    ) -> Result<usize, CampaignError>;
}

/// This machine's cores: `jobs` rayon threads (0: one per core).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Local {
    /// Worker threads (0: one per core).
    pub jobs: usize,
}

impl Backend for Local {
    fn run(
        &self,
        root: &Path,
        scratch: &Path,
        options: &CampaignOptions,
        pending: &[u64],
        done: &RowSink<'_>,
    ) -> Result<usize, CampaignError> {
        let (config, seed) = (&options.config, options.seed);
        let params = Parameters::bundled().map_err(|e| CampaignError::Parameters(e.to_string()))?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs)
            .build()
            .map_err(|e| CampaignError::Threads(e.to_string()))?;
        pool.install(|| {
            pending.par_iter().try_for_each(|&index| done(run_case(root, scratch, &params, config, seed, index)))
        })?;
        Ok(pool.current_num_threads())
    }
}
