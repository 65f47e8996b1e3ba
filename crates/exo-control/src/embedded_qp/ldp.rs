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
//!
//! A row that is the negation of the row before it (`-a_{i-1}`, entry by entry, zeros as
//! zeros: the two bounds of one quantity, `lo <= a'x <= hi`) is that row's *mirror*: its
//! transform is the negation of its partner's wherever that is not zero, exactly (negation
//! commutes with IEEE rounding; only an exact zero's sign can differ), so it is not
//! substituted again. Its entries are copied negated when the partner's are all nonzero, and
//! substituted on their own otherwise; its scale is the partner's (the squares are the same).
//! The solver's products with a mirror are likewise its partner's negated ([`Ldp::is_mirror`]).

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
    /// Bit i % 32 of word i / 32: row i is the mirror of row i - 1 (module docs).
    mirror: [u32; MIRROR_WORDS],
    /// The rows substituted (not mirrors), increasing: scratch of [`Ldp::transform`].
    order: [u8; MAX_ROWS],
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
            mirror: [0; MIRROR_WORDS],
            order: [0; MAX_ROWS],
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
        self.mirror = [0; MIRROR_WORDS];
    }

    /// Writes into `p` the symmetric n x n matrix of an upper triangle given row by row
    /// (`n (n + 1) / 2` values; missing ones read as zero); its entries past n are left as they
    /// are (nothing reads them).
    pub(crate) fn symmetric_into(upper: &[f64], n: usize, p: &mut [[f64; MAX_VARS]; MAX_VARS]) {
        let mut values = upper.iter();
        for r in 0..n {
            for c in r..n {
                let v = values.next().copied().unwrap_or(0.0);
                (p[r][c], p[c][r]) = (v, v);
            }
        }
    }

    /// The lower Cholesky factor of the symmetric `p` (n x n), or the column where a pivot is
    /// not positive (relative to P's largest diagonal entry, 1e-14).
    #[cfg(test)]
    pub(crate) fn cholesky(p: &[[f64; MAX_VARS]; MAX_VARS], n: usize) -> Result<[[f64; MAX_VARS]; MAX_VARS], usize> {
        let mut l = [[0.0; MAX_VARS]; MAX_VARS];
        Self::cholesky_of(|i, j| p[i][j], n, &mut l)?;
        Ok(l)
    }

    /// [`Ldp::cholesky`] of P given by its upper triangle row by row (`n (n + 1) / 2` values, as
    /// [`Ldp::symmetric_into`] reads it; the same numbers), into `l` (its lower triangle within
    /// n written; the rest untouched).
    pub(crate) fn cholesky_upper(upper: &[f64], n: usize, l: &mut [[f64; MAX_VARS]; MAX_VARS]) -> Result<(), usize> {
        // Entry (i, j), j <= i, is upper's (j, i): row j starts at j n - j (j - 1) / 2.
        let at = |i: usize, j: usize| upper.get(j * n - j * j.saturating_sub(1) / 2 + i - j).copied().unwrap_or(0.0);
        Self::cholesky_of(at, n, l)
    }

    /// The factor of the symmetric matrix whose entry (i, j), j <= i, is `p(i, j)`.
    #[inline]
    fn cholesky_of(
        p: impl Fn(usize, usize) -> f64,
        n: usize,
        l: &mut [[f64; MAX_VARS]; MAX_VARS],
    ) -> Result<(), usize> {
        let diag_max = (0..n).fold(0.0f64, |m, i| m.max(p(i, i).abs()));
        for j in 0..n {
            let s = p(j, j) - dot(&l[j][..j], &l[j][..j]);
            let positive = s > 1e-14 * diag_max; // (false for NaN)
            if !positive {
                return Err(j);
            }
            let ljj = crate::sqrt::sqrt(s);
            l[j][j] = ljj;
            for i in j + 1..n {
                l[i][j] = (p(i, j) - dot(&l[i][..j], &l[j][..j])) / ljj;
            }
        }
        Ok(())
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
        // The mirrors (module docs), then every other row through L^-1 together, column by
        // column: the rows' substitutions are independent, so interleaving them hides each one's
        // chain of dependent steps.
        let m = self.m;
        let (mut mirror, mut nk, mut i) = ([0u32; MIRROR_WORDS], 0, 0);
        while i < m {
            // i < m <= MAX_ROWS = 96 fits u8.
            self.order[nk] = i as u8;
            nk += 1;
            if i + 1 < m && negates(&a[i + 1][..n], &a[i][..n]) {
                mirror[(i + 1) / 32] |= 1 << ((i + 1) % 32);
                i += 2;
            } else {
                i += 1;
            }
        }
        self.mirror = mirror;
        let order = &self.order[..nk];
        let rows = &mut self.rows;
        // The first column's step reads the rows of `a` (no copy of them first).
        let (inv, l0) = (self.inv_diag[0], &self.lt[0][1..n]);
        for &i in order {
            let (row, a) = (&mut rows[usize::from(i)], &a[usize::from(i)]);
            first_step(row, a, inv, l0, n);
        }
        // Two rows at a time, sharing the loads of L' (each row's arithmetic as alone).
        for k in 1..n {
            let (inv, lk) = (self.inv_diag[k], &self.lt[k][k + 1..n]);
            let mut pairs = order.chunks_exact(2);
            for pair in pairs.by_ref() {
                // `order` increases, so pair[0] < pair[1].
                let (head, tail) = rows.split_at_mut(usize::from(pair[1]));
                let (r0, r1) = (&mut head[usize::from(pair[0])], &mut tail[0]);
                let (z0, z1) = (r0[k] * inv, r1[k] * inv);
                (r0[k], r1[k]) = (z0, z1);
                for ((a0, a1), l) in r0[k + 1..n].iter_mut().zip(&mut r1[k + 1..n]).zip(lk) {
                    *a0 -= l * z0;
                    *a1 -= l * z1;
                }
            }
            for &i in pairs.remainder() {
                step(&mut rows[usize::from(i)], k, inv, lk, n);
            }
        }
        // A mirror: its partner's entries negated, or (a zero among them) its own substitution.
        // Leading entries that are +0 in both rows stay +0 through the substitution (each step
        // there subtracts a zero from +0), so a partner whose zeros are just those is copied too.
        for i in (1..m).filter(|&i| is_set(&mirror, i)) {
            let (head, tail) = rows.split_at_mut(i);
            let (partner, row) = (&head[i - 1], &mut tail[0]);
            let first = a[i - 1][..n].iter().position(|&x| x != 0.0).unwrap_or(n);
            let leading = (0..first).all(|j| a[i - 1][j].to_bits() == 0 && a[i][j].to_bits() == 0);
            if leading && partner[first..n].iter().all(|&p| p != 0.0) {
                row[..first].fill(0.0);
                for (r, &p) in row[first..n].iter_mut().zip(&partner[first..n]) {
                    *r = -p;
                }
            } else {
                first_step(row, &a[i], self.inv_diag[0], &self.lt[0][1..n], n);
                for k in 1..n {
                    step(row, k, self.inv_diag[k], &self.lt[k][k + 1..n], n);
                }
            }
        }
        let mut largest = 0.0f64;
        for i in 0..m {
            let s = if is_set(&mirror, i) {
                self.scale[i - 1]
            } else {
                crate::sqrt::sqrt(dot(&rows[i][..n], &rows[i][..n]))
            };
            self.scale[i] = s;
            largest = largest.max(s);
        }
        // A mirror's (L^-1 a)'v is its partner's negated, unless that is zero (module docs).
        let mut partner_mv = 0.0;
        for i in 0..self.m {
            let s = self.scale[i];
            if s <= ZERO_ROW * largest || s == 0.0 {
                self.scale[i] = 0.0;
                self.rows[i] = [0.0; MAX_VARS];
                self.d[i] = b[i];
                partner_mv = 0.0;
            } else {
                let row = &mut self.rows[i];
                let mv =
                    if is_set(&mirror, i) && partner_mv != 0.0 { -partner_mv } else { dot(&row[..n], &self.v[..n]) };
                row[..n].iter_mut().for_each(|r| *r /= s);
                self.d[i] = (b[i] + mv) / s;
                partner_mv = mv;
            }
        }
    }

    /// True when row i is the mirror of row i - 1 (module docs): its products are row i - 1's
    /// negated wherever those are not zero (and zero where they are).
    pub(crate) fn is_mirror(&self, i: usize) -> bool {
        i < MAX_ROWS && is_set(&self.mirror, i)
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

/// The substitution's first column step for one row: z_0 = a_0 / L_00, z_j = a_j - L_j0 z_0.
#[inline]
fn first_step(row: &mut [f64; MAX_VARS], a: &[f64; MAX_VARS], inv: f64, l0: &[f64], n: usize) {
    let z0 = a[0] * inv;
    row[0] = z0;
    for ((zj, &aj), l) in row[1..n].iter_mut().zip(&a[1..n]).zip(l0) {
        *zj = aj - l * z0;
    }
}

/// The substitution's column step k for one row: z_k /= L_kk, z_j -= L_jk z_k below it.
#[inline]
fn step(row: &mut [f64; MAX_VARS], k: usize, inv: f64, lk: &[f64], n: usize) {
    let zk = row[k] * inv;
    row[k] = zk;
    for (zj, l) in row[k + 1..n].iter_mut().zip(lk) {
        *zj -= l * zk;
    }
}

/// Words of [`Ldp`]'s mirror bits.
const MIRROR_WORDS: usize = MAX_ROWS.div_ceil(32);

/// Bit `i` of `bits` (`i < MAX_ROWS`).
#[inline]
fn is_set(bits: &[u32; MIRROR_WORDS], i: usize) -> bool {
    bits[i / 32] >> (i % 32) & 1 == 1
}

/// True when `x` is `-y` entry by entry (zeros of either sign match zeros).
#[inline]
fn negates(x: &[f64], y: &[f64]) -> bool {
    x.iter().zip(y).all(|(&x, &y)| x == -y)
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

#[cfg(test)]
mod tests {
    use super::{dot, Ldp, MAX_ROWS, MAX_VARS, ZERO_ROW};

    /// The transform before mirrors (every row substituted, one at a time): the reference.
    fn reference(
        ldp: &mut Ldp,
        l: &[[f64; MAX_VARS]; MAX_VARS],
        q: &[f64; MAX_VARS],
        a: &[[f64; MAX_VARS]; MAX_ROWS],
        b: &[f64; MAX_ROWS],
    ) {
        let (n, m) = (ldp.n, ldp.m);
        for k in 0..n {
            for j in k..n {
                ldp.lt[k][j] = l[j][k];
            }
            ldp.inv_diag[k] = 1.0 / l[k][k];
        }
        ldp.v = *q;
        super::forward(&ldp.lt, &ldp.inv_diag, n, &mut ldp.v);
        for i in 0..m {
            let row = &mut ldp.rows[i];
            *row = a[i];
            for k in 0..n {
                let zk = row[k] * ldp.inv_diag[k];
                row[k] = zk;
                for j in k + 1..n {
                    row[j] -= ldp.lt[k][j] * zk;
                }
            }
        }
        let mut largest = 0.0f64;
        for i in 0..m {
            ldp.scale[i] = libm::sqrt(dot(&ldp.rows[i][..n], &ldp.rows[i][..n]));
            largest = largest.max(ldp.scale[i]);
        }
        for i in 0..m {
            let s = ldp.scale[i];
            if s <= ZERO_ROW * largest || s == 0.0 {
                ldp.scale[i] = 0.0;
                ldp.rows[i] = [0.0; MAX_VARS];
                ldp.d[i] = b[i];
            } else {
                let mv = dot(&ldp.rows[i][..n], &ldp.v[..n]);
                ldp.rows[i][..n].iter_mut().for_each(|r| *r /= s);
                ldp.d[i] = (b[i] + mv) / s;
            }
        }
    }

    /// Rows with mirrors (dense, sparse with zeros of both signs, a zero row, cancelling
    /// entries): the transform bit for bit the reference's, the mirrors found.
    #[test]
    fn mirrors_transform_bit_for_bit_as_every_row_substituted() {
        let mut seed = 11u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for n in [1, 4, 9, 15] {
            let mut p = [[0.0; MAX_VARS]; MAX_VARS];
            let g: [[f64; MAX_VARS]; MAX_VARS] = core::array::from_fn(|_| core::array::from_fn(|_| next()));
            for r in 0..n {
                for c in 0..n {
                    p[r][c] = (0..n).map(|k| g[r][k] * g[c][k]).sum::<f64>() + if r == c { 1.0 } else { 0.0 };
                }
            }
            let l = Ldp::cholesky(&p, n).expect("SPD");
            let q: [f64; MAX_VARS] = core::array::from_fn(|_| next());
            let m = 40;
            let mut a = [[0.0; MAX_VARS]; MAX_ROWS];
            let mut b = [0.0; MAX_ROWS];
            let mut i = 0;
            let mut mirrors = 0;
            while i < m {
                let kind = i % 5;
                for c in 0..n {
                    a[i][c] = match kind {
                        0 | 1 => next(),
                        2 => {
                            if c == i % n {
                                1.0
                            } else if c % 2 == 0 {
                                0.0
                            } else {
                                -0.0
                            }
                        }
                        3 => 0.0,
                        _ => {
                            if c < n / 2 {
                                0.5
                            } else {
                                next()
                            }
                        }
                    };
                }
                b[i] = next();
                if i + 1 < m && kind != 1 {
                    for c in 0..n {
                        a[i + 1][c] = -a[i][c];
                    }
                    if kind == 2 && n > 1 {
                        a[i + 1][(i + 1) % n] = 0.0;
                        a[i][(i + 1) % n] = -0.0;
                    }
                    b[i + 1] = next();
                    mirrors += 1;
                    i += 2;
                } else {
                    i += 1;
                }
            }
            let (mut got, mut want) = (Ldp::new(n, m), Ldp::new(n, m));
            got.transform(&l, &q, &a, &b);
            reference(&mut want, &l, &q, &a, &b);
            let found = (0..m).filter(|&i| got.is_mirror(i)).count();
            assert_eq!(found, mirrors, "n {n}");
            for i in 0..m {
                for c in 0..n {
                    assert_eq!(got.rows[i][c].to_bits(), want.rows[i][c].to_bits(), "n {n} row {i} col {c}");
                }
                assert_eq!(got.d[i].to_bits(), want.d[i].to_bits(), "n {n} d {i}");
                assert_eq!(got.scale[i].to_bits(), want.scale[i].to_bits(), "n {n} scale {i}");
            }
        }
    }
}
