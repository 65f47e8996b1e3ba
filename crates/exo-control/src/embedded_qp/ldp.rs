//! The QP as a least-distance problem (DAQP's transformation, Arnström et al. 2022, Section II):
//! with the Cholesky factor P = L L' and u = L'x + v, v = L^-1 q,
//!
//! ```text
//! 1/2 x'Px + q'x = 1/2 |u|^2 - 1/2 |v|^2,    a_i'x <= b_i  <=>  m_i'u <= d_i,
//! m_i = L^-1 a_i / s_i,   d_i = (b_i + (L^-1 a_i)'v) / s_i,   s_i = |L^-1 a_i|
//! ```
//!
//! Every row is scaled to unit norm in u, so a row's violation is a distance and the Gram
//! matrix of the working set has a unit diagonal. A row with s_i = 0 (up to rounding: below
//! [`ZERO_ROW`] times the largest) is a zero row, kept out of the working set.

// The triangular kernels index rows and columns of fixed-size arrays together, within n.
#![allow(clippy::needless_range_loop)]

use super::{MAX_ROWS, MAX_VARS};

/// A row whose norm in u is below this fraction of the largest row's is a zero row.
pub(crate) const ZERO_ROW: f64 = 1e-14;

/// The transformed problem: L, v, the unit rows m_i, their offsets d_i and scales s_i.
#[derive(Debug, Clone)]
pub(crate) struct Ldp {
    pub(crate) n: usize,
    pub(crate) m: usize,
    /// L' (upper; row k is L's column k), so both substitutions run along rows.
    pub(crate) lt: [[f64; MAX_VARS]; MAX_VARS],
    /// 1 / L_kk.
    pub(crate) inv_diag: [f64; MAX_VARS],
    /// v = L^-1 q.
    pub(crate) v: [f64; MAX_VARS],
    /// Unit rows m_i (zero for a zero row).
    pub(crate) rows: [[f64; MAX_VARS]; MAX_ROWS],
    /// Offsets d_i (b_i for a zero row).
    pub(crate) d: [f64; MAX_ROWS],
    /// Scales s_i = |L^-1 a_i| (0 for a zero row).
    pub(crate) scale: [f64; MAX_ROWS],
}

impl Ldp {
    /// An empty transform of `n` variables and `m` rows.
    pub(crate) fn new(n: usize, m: usize) -> Ldp {
        Ldp {
            n,
            m,
            lt: [[0.0; MAX_VARS]; MAX_VARS],
            inv_diag: [0.0; MAX_VARS],
            v: [0.0; MAX_VARS],
            rows: [[0.0; MAX_VARS]; MAX_ROWS],
            d: [0.0; MAX_ROWS],
            scale: [0.0; MAX_ROWS],
        }
    }

    /// Empties the transform in place for `n` variables and `m` rows, but for L' and the rows,
    /// which [`Ldp::transform`] writes before anything reads them.
    pub(crate) fn reset(&mut self, n: usize, m: usize) {
        (self.n, self.m) = (n, m);
        self.inv_diag = [0.0; MAX_VARS];
        self.v = [0.0; MAX_VARS];
        self.d = [0.0; MAX_ROWS];
        self.scale = [0.0; MAX_ROWS];
    }

    /// The symmetric n x n matrix of an upper triangle given row by row (`n (n + 1) / 2` values;
    /// missing ones read as zero).
    pub(crate) fn symmetric(upper: &[f64], n: usize) -> [[f64; MAX_VARS]; MAX_VARS] {
        let mut p = [[0.0; MAX_VARS]; MAX_VARS];
        let mut values = upper.iter();
        for r in 0..n {
            for c in r..n {
                let v = values.next().copied().unwrap_or(0.0);
                (p[r][c], p[c][r]) = (v, v);
            }
        }
        p
    }

    /// The lower Cholesky factor of the symmetric `p` (n x n), or the column where a pivot is
    /// not positive (relative to P's largest diagonal entry, 1e-14).
    pub(crate) fn cholesky(p: &[[f64; MAX_VARS]; MAX_VARS], n: usize) -> Result<[[f64; MAX_VARS]; MAX_VARS], usize> {
        let mut l = [[0.0; MAX_VARS]; MAX_VARS];
        let diag_max = (0..n).fold(0.0f64, |m, i| m.max(p[i][i].abs()));
        for j in 0..n {
            let s = p[j][j] - dot(&l[j][..j], &l[j][..j]);
            let positive = s > 1e-14 * diag_max; // (false for NaN)
            if !positive {
                return Err(j);
            }
            let ljj = libm::sqrt(s);
            l[j][j] = ljj;
            for i in j + 1..n {
                l[i][j] = (p[i][j] - dot(&l[i][..j], &l[j][..j])) / ljj;
            }
        }
        Ok(l)
    }

    /// Sets L (from [`Ldp::cholesky`]), then v, the unit rows and offsets of `a` and `b`
    /// (m rows, row-major over n columns).
    pub(crate) fn transform(
        &mut self,
        l: &[[f64; MAX_VARS]; MAX_VARS],
        q: &[f64; MAX_VARS],
        a: &[[f64; MAX_VARS]; MAX_ROWS],
        b: &[f64; MAX_ROWS],
    ) {
        let n = self.n;
        for k in 0..n {
            for j in k..n {
                self.lt[k][j] = l[j][k];
            }
            self.inv_diag[k] = 1.0 / l[k][k];
        }
        self.v = *q;
        forward(&self.lt, &self.inv_diag, n, &mut self.v);
        // All rows through L^-1 together, column by column: the rows' substitutions are
        // independent, so interleaving them hides each one's chain of dependent steps.
        let m = self.m;
        let rows = &mut self.rows[..m];
        // The first column's step reads the rows of `a` (no copy of them first).
        let (inv, l0) = (self.inv_diag[0], &self.lt[0][1..n]);
        for (row, a) in rows.iter_mut().zip(a) {
            let z0 = a[0] * inv;
            row[0] = z0;
            for ((zj, &aj), l) in row[1..n].iter_mut().zip(&a[1..n]).zip(l0) {
                *zj = aj - l * z0;
            }
        }
        // Two rows at a time, sharing the loads of L' (each row's arithmetic as alone).
        for k in 1..n {
            let (inv, lk) = (self.inv_diag[k], &self.lt[k][k + 1..n]);
            let mut pairs = rows.chunks_exact_mut(2);
            for pair in pairs.by_ref() {
                let [r0, r1] = pair else { continue };
                let (z0, z1) = (r0[k] * inv, r1[k] * inv);
                (r0[k], r1[k]) = (z0, z1);
                for ((a0, a1), l) in r0[k + 1..n].iter_mut().zip(&mut r1[k + 1..n]).zip(lk) {
                    *a0 -= l * z0;
                    *a1 -= l * z1;
                }
            }
            for row in pairs.into_remainder() {
                let zk = row[k] * inv;
                row[k] = zk;
                for (zj, l) in row[k + 1..n].iter_mut().zip(lk) {
                    *zj -= l * zk;
                }
            }
        }
        let mut largest = 0.0f64;
        for (row, s) in rows.iter().zip(&mut self.scale[..m]) {
            *s = libm::sqrt(dot(&row[..n], &row[..n]));
            largest = largest.max(*s);
        }
        for i in 0..self.m {
            let s = self.scale[i];
            if s <= ZERO_ROW * largest || s == 0.0 {
                self.scale[i] = 0.0;
                self.rows[i] = [0.0; MAX_VARS];
                self.d[i] = b[i];
            } else {
                let row = &mut self.rows[i];
                let mv = dot(&row[..n], &self.v[..n]);
                row[..n].iter_mut().for_each(|r| *r /= s);
                self.d[i] = (b[i] + mv) / s;
            }
        }
    }

    /// True when row i is a zero row.
    pub(crate) fn is_zero_row(&self, i: usize) -> bool {
        self.scale[i] == 0.0
    }

    /// x = L^-T (u - v) into `x`.
    pub(crate) fn x_of(&self, u: &[f64; MAX_VARS], x: &mut [f64; MAX_VARS]) {
        let n = self.n;
        for k in 0..n {
            x[k] = u[k] - self.v[k];
        }
        // Back substitution with L' (upper).
        for k in (0..n).rev() {
            x[k] = (x[k] - dot(&self.lt[k][k + 1..n], &x[k + 1..n])) * self.inv_diag[k];
        }
    }
}

/// z <- L^-1 z (n entries), column by column: z_k /= L_kk, then z_j -= L_jk z_k for j > k
/// (independent updates along L's column, a row of L').
fn forward(lt: &[[f64; MAX_VARS]; MAX_VARS], inv_diag: &[f64; MAX_VARS], n: usize, z: &mut [f64; MAX_VARS]) {
    for k in 0..n {
        let zk = z[k] * inv_diag[k];
        z[k] = zk;
        for (zj, l) in z[k + 1..n].iter_mut().zip(&lt[k][k + 1..n]) {
            *zj -= l * zk;
        }
    }
}

/// The dot product of two equally long slices, in four partial sums (short dependency chains).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    let mut acc = [0.0; 4];
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}
