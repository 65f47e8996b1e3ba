//! A [`QpPattern`](super::QpPattern) compressed to Clarabel's CSC layout (std builds): the
//! checks of its entries and the map from the caller's order to the stored one.
#![deny(clippy::indexing_slicing)]

use super::error::{PatternDefect, QpError};

/// One matrix of a vertical stack handed to [`CscLayout::stacked`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Block<'a> {
    /// Its name in error reports (`"P"` also selects the upper-triangle check).
    pub(crate) matrix: &'static str,
    /// Its first row in the stack.
    pub(crate) offset: usize,
    /// Its number of rows.
    pub(crate) rows: usize,
    /// Its pattern, in the caller's order.
    pub(crate) entries: &'a [(usize, usize)],
}

/// A pattern compressed to Clarabel's CSC layout, with the map from the caller's order.
#[derive(Debug, Clone)]
pub(crate) struct CscLayout {
    pub(crate) colptr: Vec<usize>,
    pub(crate) rowval: Vec<usize>,
    /// `slot[k]`: position in `rowval`/`nzval` of the caller's k-th entry.
    pub(crate) slot: Vec<usize>,
}

impl CscLayout {
    /// Compresses `blocks` stacked vertically into one `ncols`-column CSC pattern, checking
    /// every entry. The caller's order runs through the blocks in turn.
    pub(crate) fn stacked(ncols: usize, blocks: &[Block<'_>]) -> Result<Self, QpError> {
        let bad = |matrix, index, (row, col), defect| QpError::BadPattern { matrix, index, row, col, defect };
        // (column, stacked row, caller's index): sorting gives CSC order.
        let mut keyed: Vec<(usize, usize, usize)> = Vec::with_capacity(blocks.iter().map(|b| b.entries.len()).sum());
        for b in blocks {
            for (index, &(r, c)) in b.entries.iter().enumerate() {
                if r >= b.rows || c >= ncols {
                    return Err(bad(b.matrix, index, (r, c), PatternDefect::OutOfRange));
                }
                if b.matrix == "P" && r > c {
                    return Err(bad(b.matrix, index, (r, c), PatternDefect::BelowDiagonal));
                }
                keyed.push((c, b.offset + r, keyed.len()));
            }
        }
        keyed.sort_unstable();
        let mut colptr = vec![0usize; ncols + 1];
        let mut rowval = Vec::with_capacity(keyed.len());
        let mut slot = vec![0usize; keyed.len()];
        let mut previous = None;
        for (pos, &(c, r, k)) in keyed.iter().enumerate() {
            if previous == Some((c, r)) {
                // The later of the two listings is reported.
                let (matrix, index, row) = locate(blocks, k, r);
                return Err(bad(matrix, index, (row, c), PatternDefect::Duplicate));
            }
            previous = Some((c, r));
            // (c < ncols and k < keyed.len() by construction of `keyed`.)
            if let Some(count) = colptr.get_mut(c + 1) {
                *count += 1;
            }
            rowval.push(r);
            if let Some(s) = slot.get_mut(k) {
                *s = pos;
            }
        }
        // Counts to offsets (colptr[0] = 0).
        let mut offset = 0;
        for c in colptr.iter_mut() {
            offset += *c;
            *c = offset;
        }
        Ok(CscLayout { colptr, rowval, slot })
    }
}

/// The block, in-block index and in-block row of the caller's k-th entry (for error reports).
fn locate(blocks: &[Block<'_>], mut k: usize, stacked_row: usize) -> (&'static str, usize, usize) {
    for b in blocks {
        if k < b.entries.len() {
            return (b.matrix, k, stacked_row - b.offset);
        }
        k -= b.entries.len();
    }
    ("A", k, stacked_row)
}
