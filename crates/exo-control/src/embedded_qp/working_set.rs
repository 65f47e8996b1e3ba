//! The working set of the dual active-set method and the LDL' factor of its Gram matrix
//! G = M_W M_W' (unit rows, so G has a unit diagonal), kept up to date by recursive updates
//! (Arnström et al. 2022, Section IV): a row joins with one forward substitution, a row leaves
//! with a rank-one update of the trailing block (Gill, Golub, Murray & Saunders 1974, method C1).
//!
//! A row dependent on the others joins with a zero pivot (it is always the last one, and the
//! set is then "singular"); the null vector of G is then L^-T e_last.

// The triangular kernels index rows and columns of fixed-size arrays together, within len.
#![allow(clippy::needless_range_loop)]

use super::ldp::dot;
use super::{MAX_ACTIVE, MAX_ROWS};

/// The rows in the working set (in the order they joined) and L, D of G = L D L'.
#[derive(Debug, Clone)]
pub(crate) struct WorkingSet {
    len: usize,
    rows: [usize; MAX_ACTIVE],
    member: [bool; MAX_ROWS],
    /// Unit lower triangular L, its strict lower triangle row by row (row r, columns < r, at
    /// r (r - 1) / 2: [`l_row`]; the diagonal is implicit, nothing above it is stored).
    l: [f64; PACKED],
    /// The pivots D (the last one 0 when singular).
    pivot: [f64; MAX_ACTIVE],
    singular: bool,
}

impl WorkingSet {
    pub(crate) fn new() -> WorkingSet {
        WorkingSet {
            len: 0,
            rows: [0; MAX_ACTIVE],
            member: [false; MAX_ROWS],
            l: [0.0; PACKED],
            pivot: [0.0; MAX_ACTIVE],
            singular: false,
        }
    }

    /// Empties the set.
    pub(crate) fn clear(&mut self) {
        for &r in &self.rows[..self.len] {
            self.member[r] = false;
        }
        self.len = 0;
        self.singular = false;
    }

    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// The rows, in the factor's order.
    pub(crate) fn rows(&self) -> &[usize] {
        &self.rows[..self.len]
    }

    pub(crate) fn contains(&self, row: usize) -> bool {
        self.member[row]
    }

    /// True when the last row depends on the others (its pivot is zero).
    pub(crate) fn is_singular(&self) -> bool {
        self.singular
    }

    /// True when another row fits (a singular set takes none).
    pub(crate) fn has_room(&self) -> bool {
        !self.singular && self.len < MAX_ACTIVE
    }

    /// Appends `row`, whose products with the set's rows are `g` (`len` entries) and with
    /// itself 1; `dependent` forces a zero pivot (the caller knows the set already spans the
    /// space). A pivot below `tol_pivot` makes the set singular. The caller checks
    /// [`WorkingSet::has_room`] first.
    pub(crate) fn push(&mut self, row: usize, g: &[f64], tol_pivot: f64, dependent: bool) {
        let k = self.len;
        // L D l = g: forward substitution, then divide by D.
        let mut z = [0.0; MAX_ACTIVE];
        for j in 0..k {
            z[j] = g[j] - dot(l_row(&self.l, j), &z[..j]);
        }
        let mut delta = 1.0;
        for j in 0..k {
            let lj = z[j] / self.pivot[j];
            delta -= lj * z[j];
            self.l[at(k, j)] = lj;
        }
        let independent = delta > tol_pivot; // (false for NaN)
        self.singular = dependent || !independent;
        self.pivot[k] = if self.singular { 0.0 } else { delta };
        self.rows[k] = row;
        self.member[row] = true;
        self.len = k + 1;
    }

    /// Drops the last row (no update needed).
    pub(crate) fn pop(&mut self) {
        if self.len > 0 {
            self.len -= 1;
            self.member[self.rows[self.len]] = false;
            self.singular = false;
        }
    }

    /// Removes the row at position `pos`: the rows after it move up one, and the trailing block
    /// takes the rank-one update L33 D3 L33' + d_pos l32 l32'. A zero last pivot that the update
    /// lifts above `tol_pivot` makes the set regular again.
    pub(crate) fn remove(&mut self, pos: usize, tol_pivot: f64) {
        let k = self.len;
        if pos >= k {
            return;
        }
        self.member[self.rows[pos]] = false;
        let mut w = [0.0; MAX_ACTIVE];
        for r in pos + 1..k {
            w[r] = self.l[at(r, pos)];
        }
        let mut alpha = self.pivot[pos];
        // Rank-one update of rows/columns pos+1..k (method C1), written in place.
        for j in pos + 1..k {
            let p = w[j];
            let d_old = self.pivot[j];
            let d_new = d_old + alpha * p * p;
            let beta = if d_new > 0.0 { p * alpha / d_new } else { 0.0 };
            if d_new > 0.0 {
                alpha *= d_old / d_new;
            }
            self.pivot[j] = d_new;
            let mut i = at(j + 1, j);
            for r in j + 1..k {
                w[r] -= p * self.l[i];
                self.l[i] += beta * w[r];
                i += r;
            }
        }
        // Shift rows and columns after pos up and left.
        for r in pos + 1..k {
            for c in 0..pos {
                self.l[at(r - 1, c)] = self.l[at(r, c)];
            }
            for c in pos + 1..r {
                self.l[at(r - 1, c - 1)] = self.l[at(r, c)];
            }
            self.pivot[r - 1] = self.pivot[r];
            self.rows[r - 1] = self.rows[r];
        }
        self.len = k - 1;
        if self.singular {
            self.singular = match self.len.checked_sub(1) {
                Some(last) => {
                    let lifted = self.pivot[last] > tol_pivot; // (false for NaN)
                    !lifted
                }
                None => false,
            };
        }
    }

    /// Solves G s = rhs in place (`len` entries; the set regular).
    pub(crate) fn solve(&self, s: &mut [f64]) {
        let k = self.len;
        for j in 0..k {
            s[j] -= dot(l_row(&self.l, j), &s[..j]);
        }
        for j in 0..k {
            s[j] /= self.pivot[j];
        }
        for j in (0..k).rev() {
            let mut v = s[j];
            // Column j of L down its rows: entry (r + 1, j) is r past (r, j).
            let mut i = at(j + 1, j);
            for r in j + 1..k {
                v -= self.l[i] * s[r];
                i += r;
            }
            s[j] = v;
        }
    }

    /// The null vector p = L^-T e_last of a singular set (`len` entries, p_last = 1): the
    /// combination with M_W' p = 0.
    pub(crate) fn null_direction(&self, p: &mut [f64]) {
        let k = self.len;
        if k == 0 {
            return;
        }
        p[k - 1] = 1.0;
        for j in (0..k - 1).rev() {
            let mut v = 0.0;
            let mut i = at(j + 1, j);
            for r in j + 1..k {
                v -= self.l[i] * p[r];
                i += r;
            }
            p[j] = v;
        }
    }
}

/// Entries of L's strict lower triangle.
const PACKED: usize = MAX_ACTIVE * (MAX_ACTIVE - 1) / 2;

/// Position of L's entry (r, c), c < r.
#[inline]
fn at(r: usize, c: usize) -> usize {
    r * (r - 1) / 2 + c
}

/// Row r of L's strict lower triangle (r entries).
#[inline]
fn l_row(l: &[f64; PACKED], r: usize) -> &[f64] {
    let start = r * r.saturating_sub(1) / 2;
    &l[start..start + r]
}
