//! The fixed shape of a QP: dimensions and the sparsity patterns of P, A_eq and A_in.
#![deny(clippy::indexing_slicing)]

use alloc::vec::Vec;

/// Dimensions and sparsity patterns of `min 1/2 x'Px + q'x  s.t.  A_eq x = b_eq, A_in x <= b_in`.
///
/// Each pattern is a list of `(row, col)` entries that may be nonzero. The list's order is
/// the order of the values passed later ([`QpData`](super::QpData), `Qp::set_p`, ...),
/// so a caller fills its value slices in whatever order its assembly is natural. P is given by
/// its upper triangle only (`row <= col`); an entry on the diagonal is one value, an entry
/// above it stands for both P\[r,c\] and P\[c,r\]. An entry listed but zero at some tick is
/// fine: the pattern stays (Clarabel is set up with `input_sparse_dropzeros = false`).
///
/// Checked by the Clarabel backend (`Qp::new`, std builds): indices in range, no duplicates, P
/// upper triangular.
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

    /// Makes room for `other`'s entries (allocates: for a set-up that later refills this
    /// pattern in place).
    pub(crate) fn reserve_for(&mut self, other: &QpPattern) {
        for (v, len) in
            [(&mut self.p, other.p.len()), (&mut self.a_eq, other.a_eq.len()), (&mut self.a_in, other.a_in.len())]
        {
            v.reserve(len.saturating_sub(v.len()));
        }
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
