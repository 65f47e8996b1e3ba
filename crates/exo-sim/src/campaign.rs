//! The Monte-Carlo campaign (issue 20): runs drawn from a config of factors over the users
//! and rooms the device is designed for, and how often it stands the person up.
//!
//! - [`config`]: the TOML config (one table a factor, its distribution) and its errors;
//! - [`case`]: one run's values, drawn from the config by the run's own seed;
//! - [`scenario`]: a case as a closed-loop run (the sampled user's model, the controller
//!   fitted to the nearest library user);
//! - [`case_run`]: one run by its index, the function every backend calls;
//! - [`backend`]: where the pending runs run (the local cores; the wheel adds Ray);
//! - [`runner`]: the runs on a backend, journalled and resumed;
//! - [`runs_table`]: `runs.parquet`, the journal's rows as a typed table;
//! - [`plots`]: the report's PNGs (success over chair height and user mass, outcomes by factor);
//! - [`summary`]: `campaign.json`, the success rate and its interval;
//! - [`bins`]: how the report splits the runs (chair height x user mass, each factor's bins);
//! - [`report`]: `REPORT.md`, the outcomes by cell and factor and the worst runs;
//! - [`files`]: a whole campaign and its files, as the command line and the wheel run it;
//! - [`journal`]: the crash-safe journal of finished runs, which a campaign resumes from;
//! - [`wilson`]: the success rate's confidence interval.

pub mod backend;
pub mod bins;
pub mod case;
pub mod case_run;
pub mod config;
pub mod files;
pub mod journal;
pub mod plots;
pub mod report;
pub mod runner;
pub mod runs_table;
pub mod scenario;
pub mod summary;
pub mod wilson;

pub use crate::outcome::Outcome;
pub use backend::{Backend, Local, RowSink};
pub use case::{run_seed, Case, DrawError};
pub use case_run::{error_row, run_case, run_cases};
pub use config::{Config, ConfigError, Dist, Draw, Key, Value, DEFAULT_CONFIG};
pub use files::{campaign, campaign_on, load_config, CampaignFilesError};
pub use journal::{Header, Journal, JournalError, Row, BUILD_ID, JOURNAL_VERSION};
pub use runner::{outcome_counts, run, Campaign, CampaignError, CampaignOptions, JOURNAL_FILE};
pub use runs_table::RUNS_TABLE_FILE;
pub use summary::CampaignSummary;
pub use wilson::{wilson, Z95};
