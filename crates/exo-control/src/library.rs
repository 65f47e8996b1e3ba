//! The motion library (`trajectories/library/`, built by `python -m exo_traj library`): both
//! motions optimised over a grid of chair heights for every Table 1 user, and the motion for
//! a chair height between its cells.
//!
//! [`Library::select`] takes the solved cells of one motion and user around a chair height:
//! the cell itself on a grid height, else the blend of its two neighbours on the grid
//! ([`crate::blend`]) where both are solved and share outputs and domains, else the nearest
//! cell if it is within
//! [`NEAREST_MAX_M`]. A height outside the solved cells' range (beyond [`EDGE_M`]) is an error,
//! never an extrapolation.

#![deny(clippy::indexing_slicing)]

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::blend::{blend, Unblendable};
use crate::motion::{sha256_hex, Motion, MotionError};

/// The index's file name in the library directory.
pub const INDEX: &str = "index.json";
/// The index format this reader knows.
pub const FORMAT_VERSION: u64 = 1;
/// A height this close to a cell is that cell, m.
pub const ON_CELL_M: f64 = 1e-6;
/// A height this far outside the solved range is taken as its end cell, m (an estimate's
/// noise at the grid's ends); farther out is [`LibraryError::OutsideRange`].
pub const EDGE_M: f64 = 0.005;
/// Where two neighbours do not blend, the nearest cell serves a height at most this far
/// from it, m (half the grid's 0.05 m spacing and a little more).
pub const NEAREST_MAX_M: f64 = 0.03;

/// What is wrong with a library or a request of it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LibraryError {
    /// The index cannot be read.
    #[error("{}: cannot read the library index: {source}", .file.display())]
    Io {
        /// The index file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The index is not the JSON this reader knows.
    #[error("{}: {field}: {message}", .file.display())]
    Index {
        /// The index file.
        file: PathBuf,
        /// The field, e.g. `cells[3].chair_height_m`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The library has no solved cell of this motion and user.
    #[error("{}: no solved cell of {motion} for user {user}", .dir.display())]
    NoCells {
        /// The library directory.
        dir: PathBuf,
        /// The motion.
        motion: String,
        /// The user.
        user: String,
    },
    /// The chair height is outside the solved cells' range.
    #[error("chair height {height:.3} m is outside the library's {lo:.2}-{hi:.2} m for {motion}, user {user}")]
    OutsideRange {
        /// The motion.
        motion: String,
        /// The user.
        user: String,
        /// The height asked for, m.
        height: f64,
        /// The lowest solved cell, m.
        lo: f64,
        /// The highest solved cell, m.
        hi: f64,
    },
    /// The neighbours do not blend and the nearest cell is too far.
    #[error("chair height {height:.3} m: the cells at {lo:.2} and {hi:.2} m do not blend ({why}) and the nearest is more than {NEAREST_MAX_M} m away")]
    Gap {
        /// The height asked for, m.
        height: f64,
        /// The neighbour below, m.
        lo: f64,
        /// The neighbour above, m.
        hi: f64,
        /// Why they do not blend.
        why: Unblendable,
    },
    /// A cell's file is not the one the index records.
    #[error("{}: SHA-256 {found} is not the index's {expected}", .file.display())]
    Changed {
        /// The cell's file.
        file: PathBuf,
        /// The index's hash.
        expected: String,
        /// The file's.
        found: String,
    },
    /// A cell's file does not load.
    #[error("{0}")]
    Motion(#[from] MotionError),
    /// A cell's motion is not what the index says it is.
    #[error("{}: {message}", .file.display())]
    Inconsistent {
        /// The cell's file.
        file: PathBuf,
        /// What disagrees.
        message: String,
    },
}

/// One cell of the index.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Cell {
    /// `chair-to-stand` or `chair-to-crouch-to-stand`.
    pub motion: String,
    /// `nominal`, `user1`, `user2` or `user3`.
    pub user: String,
    /// The cell's chair height, m.
    pub chair_height_m: f64,
    /// The MCAP file, relative to the library directory.
    pub file: String,
    /// `solved` or `failed`.
    pub status: String,
    /// SHA-256 of the file (solved cells).
    #[serde(default)]
    pub sha256: Option<String>,
    /// Why it failed (failed cells).
    #[serde(default)]
    pub reason: Option<String>,
}

#[derive(Deserialize)]
struct IndexFile {
    format_version: u64,
    heights_m: Vec<f64>,
    cells: Vec<Cell>,
}

/// A cell a selection used and its weight in the blend.
#[derive(Debug, Clone, PartialEq)]
pub struct CellUse {
    /// The cell's chair height, m.
    pub chair_height_m: f64,
    /// Its weight (the weights sum to 1).
    pub weight: f64,
    /// Its file, relative to the library directory.
    pub file: String,
}

/// The motion for a chair height and the cells it came from.
#[derive(Debug, Clone)]
pub struct Selection {
    /// The motion the controller tracks.
    pub motion: Motion,
    /// The cells: one (a grid height, the nearest) or two (a blend).
    pub cells: Vec<CellUse>,
}

/// A loaded index.
#[derive(Debug, Clone)]
pub struct Library {
    dir: PathBuf,
    heights: Vec<f64>,
    cells: Vec<Cell>,
}

impl Library {
    /// Reads and checks `dir/index.json` (the cells' files are read by [`Library::select`]).
    pub fn load(dir: impl AsRef<Path>) -> Result<Library, LibraryError> {
        let dir = dir.as_ref().to_path_buf();
        let file = dir.join(INDEX);
        let text = std::fs::read_to_string(&file).map_err(|source| LibraryError::Io { file: file.clone(), source })?;
        let de = &mut serde_json::Deserializer::from_str(&text);
        let index: IndexFile = serde_path_to_error::deserialize(de).map_err(|e| LibraryError::Index {
            file: file.clone(),
            field: e.path().to_string(),
            message: e.inner().to_string(),
        })?;
        let bad = |field: String, message: String| LibraryError::Index { file: file.clone(), field, message };
        if index.format_version != FORMAT_VERSION {
            return Err(bad(
                "format_version".into(),
                format!("{} (this reader knows {FORMAT_VERSION})", index.format_version),
            ));
        }
        for (i, c) in index.cells.iter().enumerate() {
            if !(c.chair_height_m.is_finite() && c.chair_height_m > 0.0) {
                return Err(bad(
                    format!("cells[{i}].chair_height_m"),
                    format!("{} is not a positive height", c.chair_height_m),
                ));
            }
            match c.status.as_str() {
                "solved" if c.sha256.is_none() => {
                    return Err(bad(format!("cells[{i}].sha256"), "missing for a solved cell".into()))
                }
                "solved" | "failed" => {}
                other => return Err(bad(format!("cells[{i}].status"), format!("{other:?} is not solved or failed"))),
            }
            if Path::new(&c.file).is_absolute() || c.file.split('/').any(|p| p == "..") {
                return Err(bad(format!("cells[{i}].file"), format!("{:?} is not inside the library", c.file)));
            }
            let twin = index.cells.iter().take(i).any(|d| {
                d.motion == c.motion && d.user == c.user && (d.chair_height_m - c.chair_height_m).abs() < ON_CELL_M
            });
            if twin {
                return Err(bad(
                    format!("cells[{i}]"),
                    format!("a second cell of {} {} at {} m", c.motion, c.user, c.chair_height_m),
                ));
            }
        }
        Ok(Library { dir, heights: index.heights_m, cells: index.cells })
    }

    /// The library's directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The grid, m.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// Every cell of the index.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The solved cells of `motion` for `user`, by height.
    pub fn solved(&self, motion: &str, user: &str) -> Vec<&Cell> {
        let mut out: Vec<&Cell> =
            self.cells.iter().filter(|c| c.motion == motion && c.user == user && c.status == "solved").collect();
        out.sort_by(|a, b| a.chair_height_m.total_cmp(&b.chair_height_m));
        out
    }

    /// The solved range of `motion` for `user`, m.
    pub fn range(&self, motion: &str, user: &str) -> Option<(f64, f64)> {
        let cells = self.solved(motion, user);
        Some((cells.first()?.chair_height_m, cells.last()?.chair_height_m))
    }

    /// Loads a cell's motion, checking its hash and that it is the cell the index says.
    pub fn load_cell(&self, cell: &Cell) -> Result<Motion, LibraryError> {
        let file = self.dir.join(&cell.file);
        let bytes = std::fs::read(&file).map_err(|source| MotionError::Io { file: file.clone(), source })?;
        let found = sha256_hex(&bytes);
        if let Some(expected) = &cell.sha256 {
            if *expected != found {
                return Err(LibraryError::Changed { file, expected: expected.clone(), found });
            }
        }
        let motion = Motion::from_bytes(&bytes, &file)?;
        let name = cell.motion.replace('-', "_");
        if motion.meta.name != name
            || motion.meta.user.name != cell.user
            || (motion.meta.chair_height_m - cell.chair_height_m).abs() > ON_CELL_M
        {
            return Err(LibraryError::Inconsistent {
                file,
                message: format!(
                    "holds {} for {} at {} m, the index says {name} for {} at {} m",
                    motion.meta.name, motion.meta.user.name, motion.meta.chair_height_m, cell.user, cell.chair_height_m
                ),
            });
        }
        Ok(motion)
    }

    /// The motion of `motion` (`chair-to-stand` ...) for `user` at chair `height` (module docs).
    pub fn select(&self, motion: &str, user: &str, height: f64) -> Result<Selection, LibraryError> {
        let cells = self.solved(motion, user);
        let (Some(first), Some(last)) = (cells.first(), cells.last()) else {
            return Err(LibraryError::NoCells { dir: self.dir.clone(), motion: motion.into(), user: user.into() });
        };
        let (lo, hi) = (first.chair_height_m, last.chair_height_m);
        if !(height.is_finite() && height >= lo - EDGE_M && height <= hi + EDGE_M) {
            return Err(LibraryError::OutsideRange { motion: motion.into(), user: user.into(), height, lo, hi });
        }
        let one = |c: &Cell| -> Result<Selection, LibraryError> {
            Ok(Selection {
                motion: self.load_cell(c)?,
                cells: vec![CellUse { chair_height_m: c.chair_height_m, weight: 1.0, file: c.file.clone() }],
            })
        };
        if height <= lo + ON_CELL_M {
            return one(first);
        }
        if height >= hi - ON_CELL_M {
            return one(last);
        }
        if let Some(c) = cells.iter().find(|c| (c.chair_height_m - height).abs() <= ON_CELL_M) {
            return one(c);
        }
        let Some(at) = cells.iter().position(|c| c.chair_height_m > height) else {
            return one(last);
        };
        let (Some(below), Some(above)) = (at.checked_sub(1).and_then(|i| cells.get(i)), cells.get(at)) else {
            return one(first);
        };
        let (below, above) = (*below, *above);
        let w = (height - below.chair_height_m) / (above.chair_height_m - below.chair_height_m);
        // A failed cell between them leaves a hole, not a span to interpolate over.
        let skipped =
            self.heights.iter().any(|h| *h > below.chair_height_m + ON_CELL_M && *h < above.chair_height_m - ON_CELL_M);
        let blended = if skipped {
            Err(Unblendable(format!(
                "the failed cell(s) between {} and {} m",
                below.chair_height_m, above.chair_height_m
            )))
        } else {
            let (a, b) = (self.load_cell(below)?, self.load_cell(above)?);
            blend(&a, &b, w)
        };
        match blended {
            Ok(motion) => Ok(Selection {
                motion,
                cells: vec![
                    CellUse { chair_height_m: below.chair_height_m, weight: 1.0 - w, file: below.file.clone() },
                    CellUse { chair_height_m: above.chair_height_m, weight: w, file: above.file.clone() },
                ],
            }),
            Err(why) => {
                let nearest = if w <= 0.5 { below } else { above };
                if (nearest.chair_height_m - height).abs() <= NEAREST_MAX_M {
                    one(nearest)
                } else {
                    Err(LibraryError::Gap { height, lo: below.chair_height_m, hi: above.chair_height_m, why })
                }
            }
        }
    }
}
