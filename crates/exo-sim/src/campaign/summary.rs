//! `campaign.json`: the success rate with its Wilson 95 % interval, the outcome counts and
//! how long the campaign took.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::{outcome_counts, wilson, Campaign, CampaignOptions, Z95};

/// The content of `campaign.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignSummary {
    /// Runs in the table.
    pub runs: u64,
    /// The campaign's seed.
    pub seed: u64,
    /// Runs of each outcome ([`crate::outcome::Outcome::ALL`]'s names).
    pub outcomes: BTreeMap<&'static str, u64>,
    /// Successes / runs.
    pub success_rate: f64,
    /// Its Wilson score interval at 95 %: [low, high].
    pub success_wilson95: [f64; 2],
    /// Runs this call made (the others were resumed from the journal).
    pub ran: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of this call, s.
    pub wall_s: f64,
    /// Runs a minute, and a minute a thread, of this call.
    pub runs_per_min: f64,
    /// As above, per thread.
    pub runs_per_min_per_thread: f64,
    /// The CPU (`/proc/cpuinfo`'s model name), for the throughput.
    pub cpu: String,
}

impl CampaignSummary {
    /// The summary of `campaign` run with `options`.
    pub fn of(campaign: &Campaign, options: &CampaignOptions) -> CampaignSummary {
        let runs = campaign.rows.len() as u64;
        let outcomes = outcome_counts(&campaign.rows);
        let ok = outcomes.get("success").copied().unwrap_or(0);
        let (lo, hi) = wilson(ok, runs, Z95).unwrap_or((f64::NAN, f64::NAN));
        let per_min = campaign.ran as f64 / (campaign.wall_s / 60.0);
        CampaignSummary {
            runs,
            seed: options.seed,
            outcomes,
            success_rate: if runs > 0 { ok as f64 / runs as f64 } else { f64::NAN },
            success_wilson95: [lo, hi],
            ran: campaign.ran,
            threads: campaign.threads,
            wall_s: campaign.wall_s,
            runs_per_min: per_min,
            runs_per_min_per_thread: per_min / campaign.threads.max(1) as f64,
            cpu: cpu_name(),
        }
    }

    /// Writes it as `dir/campaign.json`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(dir.join("campaign.json"), text + "\n")
    }
}

/// The CPU's model name (`unknown` where /proc/cpuinfo does not say).
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}
