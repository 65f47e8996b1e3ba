//! A whole campaign as `exo-sim campaign` and `exo.campaign` run it: the config read (or the
//! default), the runs on a backend, and the files written to the output directory
//! (`config.toml`, the journal `runs.jsonl`, `runs.parquet`, `campaign.json`, `REPORT.md` and
//! its PNGs).

use std::path::{Path, PathBuf};

use super::{
    report, run, runs_table, Backend, CampaignOptions, CampaignSummary, Config, Local, DEFAULT_CONFIG, RUNS_TABLE_FILE,
};

/// Why a campaign did not run or its files were not written.
#[derive(Debug, thiserror::Error)]
pub enum CampaignFilesError {
    /// The config file could not be read.
    #[error("campaign config {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The config is not valid.
    #[error(transparent)]
    Config(#[from] super::ConfigError),
    /// The runs.
    #[error(transparent)]
    Campaign(#[from] super::CampaignError),
    /// An output file.
    #[error("campaign output {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// The config at `config` (`None`: the designed range) and its text.
pub fn load_config(config: Option<&Path>) -> Result<(Config, String), CampaignFilesError> {
    match config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|source| CampaignFilesError::Read { path: path.to_path_buf(), source })?;
            Ok((Config::parse(&text, path)?, text))
        }
        None => Ok((Config::default_config()?, DEFAULT_CONFIG.to_string())),
    }
}

/// Runs `runs` runs of the config at `config` (`None`: the designed range) seeded `seed` on
/// `jobs` threads (0: one per core) into `out`, resuming its journal; returns the summary.
pub fn campaign(
    root: &Path,
    out: &Path,
    config: Option<&Path>,
    runs: u64,
    seed: u64,
    jobs: usize,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<CampaignSummary, CampaignFilesError> {
    campaign_on(root, out, config, runs, seed, &Local { jobs }, progress)
}

/// As [`campaign`], the pending runs on `backend`; the journal, `runs.parquet`,
/// `campaign.json` and `REPORT.md` with its plots are written here for every backend.
pub fn campaign_on(
    root: &Path,
    out: &Path,
    config: Option<&Path>,
    runs: u64,
    seed: u64,
    backend: &dyn Backend,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<CampaignSummary, CampaignFilesError> {
    let (parsed, text) = load_config(config)?;
    let write = |path: PathBuf| move |source| CampaignFilesError::Write { path, source };
    std::fs::create_dir_all(out).map_err(write(out.to_path_buf()))?;
    std::fs::write(out.join("config.toml"), &text).map_err(write(out.join("config.toml")))?;
    let options = CampaignOptions { config: parsed, config_text: text, runs, seed };
    let done = run(root, out, &options, backend, progress)?;
    let summary = CampaignSummary::of(&done, &options);
    summary.write(out).map_err(write(out.join("campaign.json")))?;
    runs_table::write(out, &done.rows).map_err(|e| write(out.join(RUNS_TABLE_FILE))(std::io::Error::other(e)))?;
    report::write(out, &done.rows, &summary).map_err(write(out.join("REPORT.md")))?;
    Ok(summary)
}
