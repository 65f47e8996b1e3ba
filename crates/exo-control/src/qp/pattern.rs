//! The fixed shape of a QP: dimensions and the sparsity patterns of P, A_eq and A_in.
#![deny(clippy::indexing_slicing)]

use super::status::{PatternDefect, QpError};

/// Dimensions and sparsity patterns of `min 1/2 x'Px + q'x  s.t.  A_eq x = b_eq, A_in x <= b_in`.
///
/// Each pattern is a list of `(row, col)` entries that may be nonzero. The list's order is
/// the order of the values passed later ([`QpData`](super::QpData), [`Qp::set_p`](super::Qp::set_p), ...),
/// so a caller fills its value slices in whatever order its assembly is natural. P is given by
/// its upper triangle only (`row <= col`); an entry on the diagonal is one value, an entry
/// above it stands for both P\[r,c\] and P\[c,r\]. An entry listed but zero at some tick is
/// fine: the pattern stays (Clarabel is set up with `input_sparse_dropzeros = false`).
///
/// Checked in [`Qp::new`](super::Qp::new): indices in range, no duplicates, P upper triangular.
///
/// ## Parameters
/// - `n`: number of variables (15 for the controller: 12 torques and the 3-D user force);
/// - `m_eq`, `m_in`: number of equality and inequality rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QpPattern {
    pub(crate) n: usize,
    pub(crate) m_eq: usize,
    pub(crate) m_in: usize,
    pub(crate) p: Vec<(usize, usize)>,
    pub(crate) a_eq: Vec<(usize, usize)>,
    pub(crate) a_in: Vec<(usize, usize)>,
}

impl QpPattern {
    /// A QP of `n` variables, `m_eq` equality and `m_in` inequality rows, with empty patterns.
    pub fn new(n: usize, m_eq: usize, m_in: usize) -> Self {
        QpPattern { n, m_eq, m_in, p: Vec::new(), a_eq: Vec::new(), a_in: Vec::new() }
    }

    /// Sets the upper-triangle pattern of P (replacing any earlier one).
    pub fn with_p(mut self, entries: impl IntoIterator<Item = (usize, usize)>) -> Self {
        self.p = entries.into_iter().collect();
        self
    }

    /// Sets P's pattern to its diagonal, values in the order `P[0,0], P[1,1], ...`.
    pub fn with_p_diagonal(self) -> Self {
        let n = self.n;
        self.with_p((0..n).map(|i| (i, i)))
    }

    /// Sets P's pattern to its full upper triangle, values row by row (`P[0,0], P[0,1], ..., P[1,1], ...`).
    pub fn with_p_dense(self) -> Self {
        let n = self.n;
        self.with_p((0..n).flat_map(move |r| (r..n).map(move |c| (r, c))))
    }

    /// Sets the pattern of A_eq (replacing any earlier one).
    pub fn with_a_eq(mut self, entries: impl IntoIterator<Item = (usize, usize)>) -> Self {
        self.a_eq = entries.into_iter().collect();
        self
    }

    /// Sets the pattern of A_in (replacing any earlier one).
    pub fn with_a_in(mut self, entries: impl IntoIterator<Item = (usize, usize)>) -> Self {
        self.a_in = entries.into_iter().collect();
        self
    }

    /// The entries of a `rows x cols` matrix where `mask` (row-major, `rows * cols` long) is
    /// true, in row-major order: the pattern of a dense mask, for `with_p`/`with_a_eq`/`with_a_in`.
    /// Entries past the end of a short mask are absent; a long mask's excess is ignored.
    pub fn mask_entries(rows: usize, cols: usize, mask: &[bool]) -> Vec<(usize, usize)> {
        (0..rows * cols).filter(|&k| mask.get(k).copied().unwrap_or(false)).map(|k| (k / cols, k % cols)).collect()
    }

    /// Every entry of a `rows x cols` matrix, in row-major order.
    pub fn dense_entries(rows: usize, cols: usize) -> Vec<(usize, usize)> {
        (0..rows).flat_map(|r| (0..cols).map(move |c| (r, c))).collect()
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Number of equality rows.
    pub fn m_eq(&self) -> usize {
        self.m_eq
    }
    /// Number of inequality rows.
    pub fn m_in(&self) -> usize {
        self.m_in
    }
    /// Number of values of P (entries of its upper-triangle pattern).
    pub fn nnz_p(&self) -> usize {
        self.p.len()
    }
    /// Number of values of A_eq.
    pub fn nnz_a_eq(&self) -> usize {
        self.a_eq.len()
    }
    /// Number of values of A_in.
    pub fn nnz_a_in(&self) -> usize {
        self.a_in.len()
    }
}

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
