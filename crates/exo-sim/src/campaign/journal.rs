//! The campaign's crash-safe journal (`runs.jsonl`): a header line naming the campaign, then
//! one JSON line a finished run, each appended, flushed and synced to disk before the next run
//! is counted. An interrupted campaign reopens it, keeps every whole row, drops only a torn
//! last line (the row being written when it stopped), and runs the rest.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::Case;

/// The journal's first line: which campaign its rows belong to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// The format's version.
    pub journal: u32,
    /// The campaign's seed.
    pub seed: u64,
    /// SHA-256 of the config's text (hex).
    pub config_sha256: String,
    /// The build that ran it ([`BUILD_ID`]): the rows of another build are another version's
    /// results, not to be mixed with this one's. Empty in a version 1 journal.
    #[serde(default)]
    pub build: String,
}

/// The journal's format version (2: the header names the build).
pub const JOURNAL_VERSION: u32 = 2;

/// This build's identity: exo-sim's version and a hash of the sources it is built from and the
/// data it reads (the model parameters, the motions; `build.rs`).
pub const BUILD_ID: &str = env!("EXO_SIM_BUILD_ID");

/// One finished run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    /// What was drawn.
    pub case: Case,
    /// `success`, `stood`, `aborted_seated`, `aborted_standing`, `fell` or `error`.
    pub outcome: String,
    /// Why, for `error` (and the first fault otherwise), else empty.
    pub detail: String,
    /// Every summary metric, by name (NaN where the run has none: `null`).
    pub metrics: serde_json::Map<String, serde_json::Value>,
}

/// Why the journal could not be used.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// Reading or writing failed.
    #[error("campaign journal {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A whole line (not the torn last one) does not parse.
    #[error("campaign journal {}: line {line}: {message}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// The line, 1-based.
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// The journal is another campaign's, or another build's.
    #[error(
        "campaign journal {}: it holds the campaign of seed {}, config {} and build {} (journal version {}), \
         not seed {}, config {} and build {}: use another --out, or remove it to start over",
        path.display(), found.seed, found.config_sha256, found.build, found.journal,
        wanted.seed, wanted.config_sha256, wanted.build
    )]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// Its header.
        found: Header,
        /// This campaign's.
        wanted: Header,
    },
}

/// An open journal, appending.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// Opens (or starts) the journal at `path` for the campaign `header`; returns it and the
    /// rows already finished. A torn last line is cut off the file.
    pub fn open(path: &Path, header: &Header) -> Result<(Journal, Vec<Row>), JournalError> {
        let io = |source| JournalError::Io { path: path.to_path_buf(), source };
        let mut rows = Vec::new();
        let mut keep = 0u64;
        if path.exists() {
            let mut reader = BufReader::new(File::open(path).map_err(io)?);
            let mut line = String::new();
            let mut number = 0;
            loop {
                line.clear();
                let n = reader.read_line(&mut line).map_err(io)?;
                if n == 0 || !line.ends_with('\n') {
                    break; // the end, or a torn last line (no newline yet): dropped
                }
                number += 1;
                let bad = |e: serde_json::Error| JournalError::Line {
                    path: path.to_path_buf(),
                    line: number,
                    message: e.to_string(),
                };
                if number == 1 {
                    let found: Header = serde_json::from_str(&line).map_err(bad)?;
                    if &found != header {
                        return Err(JournalError::Mismatch { path: path.to_path_buf(), found, wanted: header.clone() });
                    }
                } else {
                    rows.push(serde_json::from_str(&line).map_err(bad)?);
                }
                keep += n as u64;
            }
        }
        let file = OpenOptions::new().create(true).truncate(false).read(true).write(true).open(path).map_err(io)?;
        file.set_len(keep).map_err(io)?;
        let mut journal = Journal { path: path.to_path_buf(), file };
        journal.file.seek(std::io::SeekFrom::End(0)).map_err(io)?;
        if keep == 0 {
            journal.write_line(&serde_json::to_string(header).map_err(|e| io(std::io::Error::other(e)))?)?;
        }
        Ok((journal, rows))
    }

    /// Appends `row`, on disk when this returns.
    pub fn append(&mut self, row: &Row) -> Result<(), JournalError> {
        let text = serde_json::to_string(row)
            .map_err(|e| JournalError::Io { path: self.path.clone(), source: std::io::Error::other(e) })?;
        self.write_line(&text)
    }

    fn write_line(&mut self, text: &str) -> Result<(), JournalError> {
        let io = |source| JournalError::Io { path: self.path.clone(), source };
        let mut line = String::with_capacity(text.len() + 1);
        line.push_str(text);
        line.push('\n');
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.flush().map_err(io)?;
        self.file.sync_data().map_err(io)
    }
}
