//! The Monte-Carlo campaign (issue 20): runs drawn from a config of factors over the users
//! and rooms the device is designed for, and how often it stands the person up.
//!
//! - [`config`]: the TOML config (one table a factor, its distribution) and its errors;
//! - [`case`]: one run's values, drawn from the config by the run's own seed;
//! - [`scenario`]: a case as a closed-loop run (the sampled user's model, the controller
//!   fitted to the nearest library user);
//! - [`runner`]: the runs on the local cores, journalled and resumed;
//! - [`summary`]: `campaign.json`, the success rate and its interval;
//! - [`report`]: `REPORT.md`, the outcomes by cell and factor and the worst runs;
//! - [`files`]: a whole campaign and its files, as the command line and the wheel run it;
//! - [`journal`]: the crash-safe journal of finished runs, which a campaign resumes from;
//! - [`wilson`]: the success rate's confidence interval.

pub mod case;
pub mod config;
pub mod files;
pub mod journal;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod summary;
pub mod wilson;

pub use crate::outcome::Outcome;
pub use case::{run_seed, Case, DrawError};
pub use config::{Config, ConfigError, Dist, Draw, Key, Value, DEFAULT_CONFIG};
pub use files::{campaign, CampaignFilesError};
pub use journal::{Header, Journal, JournalError, Row, JOURNAL_VERSION};
pub use runner::{outcome_counts, run, Campaign, CampaignError, CampaignOptions, JOURNAL_FILE};
pub use summary::CampaignSummary;
pub use wilson::{wilson, Z95};
