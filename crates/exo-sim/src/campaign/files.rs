//! A whole campaign as `exo-sim campaign` and `exo.campaign` run it: the config read (or the
//! default), the runs, and the files written to the output directory (`config.toml`, the
//! journal `runs.jsonl`, `campaign.json`, `REPORT.md`).

use std::path::{Path, PathBuf};

use super::{report, run, CampaignOptions, CampaignSummary, Config, DEFAULT_CONFIG};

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
    let (parsed, text) = match config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|source| CampaignFilesError::Read { path: path.to_path_buf(), source })?;
            (Config::parse(&text, path)?, text)
        }
        None => (Config::default_config()?, DEFAULT_CONFIG.to_string()),
    };
    let write = |path: PathBuf| move |source| CampaignFilesError::Write { path, source };
    std::fs::create_dir_all(out).map_err(write(out.to_path_buf()))?;
    std::fs::write(out.join("config.toml"), &text).map_err(write(out.join("config.toml")))?;
    let options = CampaignOptions { config: parsed, config_text: text, runs, seed, jobs };
    let done = run(root, out, &options, progress)?;
    let summary = CampaignSummary::of(&done, &options);
    summary.write(out).map_err(write(out.join("campaign.json")))?;
    report::write(out, &done.rows, &summary).map_err(write(out.join("REPORT.md")))?;
    Ok(summary)
}
