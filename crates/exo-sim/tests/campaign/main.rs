//! The Monte-Carlo campaign (`exo_sim::campaign`), one test binary: the config and the draws,
//! the journal, a small campaign run, resumed and re-run by its stand lines, and its Parquet
//! table.

mod config;
mod journal;
mod run;
mod table;
