//! The SU/SP QP with its equality rows eliminated, as Clarabel solves it.
//!
//! The output rows A_eq x = b_eq (ny of them, dense over x) are solved for ny basic torques
//! x_B, chosen once at construction: with x = [x_F; x_B] (the free variables z = x_F, zeta
//! among them),
//!
//! ```text
//! x_B = c - M z,   M = B^-1 A_F,   c = B^-1 b_eq,   B = A_eq[:, basic] (ny x ny)
//! cost:  P_z = P_F + M' P_B M (dense),  q_z = q_F - M' (P_B c + q_B)
//! rows:  (A[:, F] - A[:, B] M) z <= b - A[:, B] c
//! ```
//!
//! Why: every wrench row is already dense over x, so the KKT factor's x block is dense
//! either way; the reduction takes ny variables out of every dense row and the ny equality
//! rows out of the interior-point method, at the price of 2 ny bound rows made dense (those of
//! the basic torques). The factorisation work falls with the square of the variable count
//! (benches/README.md, "The SU controller's tick"). Rows that touch no basic column keep their
//! sparsity. Allocation-free after [`Reduction::new`].

use alloc::vec;
use alloc::vec::Vec;

use nalgebra::{SMatrix, SVector, LU};

use super::elimination::{NQP, NU};
use crate::outputs::MAX_OUTPUTS;
use crate::qp::QpPattern;

/// Smallest |pivot| of B relative to its largest entry for which the reduction is used; below
/// it B counts as singular and the tick goes to the fallbacks.
const PIVOT_RATIO_MIN: f64 = 1e-10;

/// The map from the full QP over x (15) to the reduced one over z (15 - ny), and back.
#[derive(Debug, Clone)]
pub(crate) struct Reduction {
    ny: usize,
    nf: usize,
    /// Basic columns of x (ny entries, torques).
    basic: [usize; MAX_OUTPUTS],
    /// Free columns of x (nf entries, increasing; zeta's last).
    free: [usize; NQP],
    /// Per row of the full A_in: whether it touches a basic column (then dense over z).
    row_dense: Vec<bool>,
    /// Per row of A_in, its number of entries in the reduced pattern.
    row_len: Vec<u8>,
    /// The full A_in's entries (row, column), in the caller's pattern order.
    entries: Vec<(u16, u8)>,
    /// Per reduced A_in value, its column of z: the reduced pattern is row by row these.
    z: Vec<u8>,
    /// The full A_in's first rows that the pattern lists in full, row by row (its dense rows):
    /// their values are already A_in's rows, read in place rather than scattered.
    dense_prefix: usize,
    m: SMatrix<f64, MAX_OUTPUTS, NQP>,
    c: SVector<f64, MAX_OUTPUTS>,
}

impl Reduction {
    /// The reduction of a QP with pattern `full` (P diagonal, A_eq dense ny x 15), its basic
    /// columns picked among the torques by complete pivoting on `a_eq` (row-major ny x 15, the
    /// set-up state's) with column j scaled by `torque_max[j]` (an output's acceleration per
    /// unit of a torque's range). `None` when `a_eq` has no ny independent torque columns.
    pub(crate) fn new(full: &QpPattern, a_eq: &[f64], torque_max: &[f64; NU]) -> Option<Reduction> {
        let ny = full.m_eq();
        let mut work = [[0.0; NU]; MAX_OUTPUTS];
        for (r, row) in work.iter_mut().enumerate().take(ny) {
            for (c, w) in row.iter_mut().enumerate() {
                *w = a_eq[r * NQP + c] * torque_max[c];
            }
        }
        let mut basic = [usize::MAX; MAX_OUTPUTS];
        let mut used_rows = [false; MAX_OUTPUTS];
        let mut used_cols = [false; NU];
        let first_max = work.iter().take(ny).flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for _ in 0..ny {
            let mut best = (0.0, 0, 0);
            for (r, row) in work.iter().enumerate().take(ny) {
                for (c, v) in row.iter().enumerate() {
                    if !used_rows[r] && !used_cols[c] && v.abs() > best.0 {
                        best = (v.abs(), r, c);
                    }
                }
            }
            let (pivot, pr, pc) = best;
            if pivot <= PIVOT_RATIO_MIN * first_max {
                return None;
            }
            used_rows[pr] = true;
            used_cols[pc] = true;
            basic[pr] = pc;
            let prow = work[pr];
            for (r, row) in work.iter_mut().enumerate().take(ny) {
                if !used_rows[r] {
                    let f = row[pc] / prow[pc];
                    row.iter_mut().zip(prow).for_each(|(v, p)| *v -= f * p);
                }
            }
        }
        basic[..ny].sort_unstable();
        let mut free = [0; NQP];
        let mut z_of = [usize::MAX; NQP];
        let mut nf = 0;
        for (col, z) in z_of.iter_mut().enumerate() {
            if !basic[..ny].contains(&col) {
                free[nf] = col;
                *z = nf;
                nf += 1;
            }
        }
        let m_in = full.m_in();
        let mut row_dense = vec![false; m_in];
        for &(r, c) in &full.a_in {
            if z_of[c] == usize::MAX {
                row_dense[r] = true;
            }
        }
        // Reduced A_in: row by row, a dense row over z or the row's own entries mapped to z.
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); m_in];
        for &(r, c) in &full.a_in {
            if !row_dense[r] {
                rows[r].push(z_of[c]);
            }
        }
        let mut z = Vec::new();
        let mut row_len = Vec::with_capacity(m_in);
        for (r, cols) in rows.iter_mut().enumerate() {
            if row_dense[r] {
                z.extend(0..nf as u8);
                row_len.push(nf as u8);
            } else {
                cols.sort_unstable();
                z.extend(cols.iter().map(|&k| k as u8));
                row_len.push(u8::try_from(cols.len()).ok()?);
            }
        }
        let listed = |r: usize| (0..NQP).all(|c| full.a_in.get(r * NQP + c) == Some(&(r, c)));
        let mut dense_prefix = (0..m_in).take_while(|&r| listed(r)).count();
        if full.a_in[dense_prefix * NQP..].iter().any(|&(r, _)| r < dense_prefix) {
            dense_prefix = 0;
        }
        let entry = |&(r, c): &(usize, usize)| Some((u16::try_from(r).ok()?, u8::try_from(c).ok()?));
        let entries = full.a_in.iter().map(entry).collect::<Option<Vec<_>>>()?;
        Some(Reduction {
            ny,
            nf,
            basic,
            free,
            row_dense,
            row_len,
            entries,
            z,
            dense_prefix,
            m: SMatrix::zeros(),
            c: SVector::zeros(),
        })
    }

    /// An empty reduction (no variables), for a struct filled before [`Reduction::new`] can run.
    pub(crate) fn placeholder() -> Reduction {
        Reduction {
            ny: 0,
            nf: 0,
            basic: [0; MAX_OUTPUTS],
            free: [0; NQP],
            row_dense: Vec::new(),
            row_len: Vec::new(),
            entries: Vec::new(),
            z: Vec::new(),
            dense_prefix: 0,
            m: SMatrix::zeros(),
            c: SVector::zeros(),
        }
    }

    /// The reduced QP's pattern: nf variables, no equality rows, the full QP's inequality rows
    /// (allocates: for the set-up; [`Reduction::fill_pattern`] reuses a pattern's storage).
    pub(crate) fn pattern(&self) -> QpPattern {
        let mut p = QpPattern::new(0, 0, 0);
        self.fill_pattern(&mut p);
        p
    }

    /// Writes the reduced QP's pattern into `out` (P dense over z, A_in row by row: a dense row
    /// over z, a sparse one its own entries mapped to z), allocation-free within its capacity.
    pub(crate) fn fill_pattern(&self, out: &mut QpPattern) {
        let nf = self.nf;
        (out.n, out.m_eq, out.m_in) = (nf, 0, self.row_len.len());
        out.p.clear();
        out.p.extend((0..nf).flat_map(|r| (r..nf).map(move |c| (r, c))));
        out.a_eq.clear();
        out.a_in.clear();
        let mut at = 0;
        for (r, &len) in self.row_len.iter().enumerate() {
            // A slice's iterator: the extend reserves once a row (a stage switch rebuilds this).
            let z = self.z.get(at..at + usize::from(len)).unwrap_or(&[]);
            out.a_in.extend(z.iter().map(|&k| (r, usize::from(k))));
            at += usize::from(len);
        }
    }

    /// The part of the `a_full` scratch of [`Reduction::rows`] that it reads (the rows after
    /// those read in place), which must be zero off the pattern when the stage starts.
    pub(crate) fn scratch(&self) -> core::ops::Range<usize> {
        self.dense_prefix * NQP..self.row_dense.len() * NQP
    }

    /// M and c of this tick from the full `a_eq` (row-major ny x 15) and `b_eq`; false when B is
    /// numerically singular (nothing else is usable then).
    pub(crate) fn factor(&mut self, a_eq: &[f64], b_eq: &[f64]) -> bool {
        let ny = self.ny;
        // B padded with the identity to 6 x 6, the right-hand side [A_F, b_eq] padded with zeros.
        let mut b = SMatrix::<f64, MAX_OUTPUTS, MAX_OUTPUTS>::identity();
        let mut rhs = SMatrix::<f64, MAX_OUTPUTS, { NQP + 1 }>::zeros();
        let mut scale = 0.0f64;
        for r in 0..ny {
            for (k, &col) in self.basic[..ny].iter().enumerate() {
                b[(r, k)] = a_eq[r * NQP + col];
                scale = scale.max(b[(r, k)].abs());
            }
            for (k, &col) in self.free[..self.nf].iter().enumerate() {
                rhs[(r, k)] = a_eq[r * NQP + col];
            }
            rhs[(r, NQP)] = b_eq[r];
        }
        let lu = LU::new(b);
        let u = lu.u();
        if !(0..ny).all(|i| u[(i, i)].abs() > PIVOT_RATIO_MIN * scale) {
            return false;
        }
        let Some(sol) = lu.solve(&rhs) else { return false };
        for r in 0..ny {
            for k in 0..self.nf {
                self.m[(r, k)] = sol[(r, k)];
            }
            self.c[r] = sol[(r, NQP)];
        }
        self.m.iter().chain(self.c.iter()).all(|v| v.is_finite())
    }

    /// The reduced cost of the full diagonal `p` and `q` (after [`Reduction::factor`]): P_z
    /// (upper triangle row by row, as `with_p_dense` orders it) into `p_z`, q_z into `q_z`.
    pub(crate) fn cost(&self, p: &[f64], q: &[f64], p_z: &mut [f64], q_z: &mut [f64]) {
        let (ny, nf) = (self.ny, self.nf);
        let mut k = 0;
        for i in 0..nf {
            for j in i..nf {
                let mut v = if i == j { p[self.free[i]] } else { 0.0 };
                for (e, &col) in self.basic[..ny].iter().enumerate() {
                    v += self.m[(e, i)] * p[col] * self.m[(e, j)];
                }
                p_z[k] = v;
                k += 1;
            }
        }
        for (i, qz) in q_z.iter_mut().enumerate().take(nf) {
            let mut v = q[self.free[i]];
            for (e, &col) in self.basic[..ny].iter().enumerate() {
                v -= self.m[(e, i)] * (p[col] * self.c[e] + q[col]);
            }
            *qz = v;
        }
    }

    /// The reduced rows of the full `a_in` (the full pattern's order) and `b_in` (after
    /// [`Reduction::factor`]) into `a_z` (the reduced pattern's order) and `b_z`. `a_full` is
    /// scratch for the full A_in, dense row-major (at least m_in x 15), zero off the pattern.
    pub(crate) fn rows(&self, a_in: &[f64], b_in: &[f64], a_full: &mut [f64], a_z: &mut [f64], b_z: &mut [f64]) {
        let (ny, nf) = (self.ny, self.nf);
        let listed = self.dense_prefix * NQP;
        for (&(r, c), &v) in self.entries.iter().zip(a_in).skip(listed) {
            a_full[usize::from(r) * NQP + usize::from(c)] = v;
        }
        let a_full = &*a_full;
        let full_row = |r: usize| {
            if r < self.dense_prefix {
                &a_in[r * NQP..(r + 1) * NQP]
            } else {
                &a_full[r * NQP..(r + 1) * NQP]
            }
        };
        let mut k = 0;
        // The reduced row before, when dense: its position in `a_z`.
        let mut before: Option<usize> = None;
        for (r, (&dense, &len)) in self.row_dense.iter().zip(&self.row_len).enumerate() {
            let row = full_row(r);
            if dense {
                // The negation of the row before (entry by entry, zeros as zeros: a quantity's two
                // bounds) reduces to that row's negation wherever that is not zero, exactly:
                // each term's negation rounds as the term (module docs of `embedded_qp::ldp`).
                let mirrors = before.filter(|_| r > 0 && negates(row, full_row(r - 1)));
                before = Some(k);
                // The row's basic entries gathered once, its zero ones skipped: a nonzero result
                // is the full sum's bit for bit, a zero one is summed in full (`exact_sum`).
                let mut basic = [(0.0, 0); MAX_OUTPUTS];
                let mut nb = 0;
                for (e, &col) in self.basic[..ny].iter().enumerate() {
                    if row[col] != 0.0 {
                        basic[nb] = (row[col], e);
                        nb += 1;
                    }
                }
                let basic = &basic[..nb];
                let full = |start: f64, x: &dyn Fn(usize) -> f64| {
                    let mut v = start;
                    for (e, &col) in self.basic[..ny].iter().enumerate() {
                        v -= row[col] * x(e);
                    }
                    v
                };
                let mut b = b_in[r];
                for &(a, e) in basic {
                    b -= a * self.c[e];
                }
                b_z[r] = if b != 0.0 { b } else { full(b_in[r], &|e| self.c[e]) };
                let m_col = |j: usize| &self.m.as_slice()[j * MAX_OUTPUTS..(j + 1) * MAX_OUTPUTS];
                if let Some(kb) = mirrors {
                    // Where the row before's is zero, this row's own (zero) sum, in full.
                    let (head, tail) = a_z.split_at_mut(k);
                    for (j, (out, &v)) in tail[..nf].iter_mut().zip(&head[kb..kb + nf]).enumerate() {
                        *out = if v != 0.0 { -v } else { full(row[self.free[j]], &|e| m_col(j)[e]) };
                    }
                    k += nf;
                    continue;
                }
                // Two columns of z at a time, sharing the loads of the row's basic entries.
                let out = &mut a_z[k..k + nf];
                let mut j = 0;
                while j + 1 < nf {
                    let (m0, m1) = (m_col(j), m_col(j + 1));
                    let (mut v0, mut v1) = (row[self.free[j]], row[self.free[j + 1]]);
                    for &(a, e) in basic {
                        v0 -= a * m0[e];
                        v1 -= a * m1[e];
                    }
                    out[j] = if v0 != 0.0 { v0 } else { full(row[self.free[j]], &|e| m0[e]) };
                    out[j + 1] = if v1 != 0.0 { v1 } else { full(row[self.free[j + 1]], &|e| m1[e]) };
                    j += 2;
                }
                if j < nf {
                    let mj = m_col(j);
                    let mut v = row[self.free[j]];
                    for &(a, e) in basic {
                        v -= a * mj[e];
                    }
                    out[j] = if v != 0.0 { v } else { full(row[self.free[j]], &|e| mj[e]) };
                }
                k += nf;
            } else {
                before = None;
                b_z[r] = b_in[r];
                for _ in 0..len {
                    a_z[k] = row[self.free[usize::from(self.z[k])]];
                    k += 1;
                }
            }
        }
    }

    /// x of a reduced solution z: x_F = z, x_B = c - M z.
    pub(crate) fn expand(&self, z: &[f64], x: &mut SVector<f64, NQP>) {
        for (k, &col) in self.free[..self.nf].iter().enumerate() {
            x[col] = z[k];
        }
        for (e, &col) in self.basic[..self.ny].iter().enumerate() {
            let mut v = self.c[e];
            for (k, zk) in z.iter().enumerate().take(self.nf) {
                v -= self.m[(e, k)] * zk;
            }
            x[col] = v;
        }
    }
}

/// True when `x` is `-y` entry by entry (zeros of either sign match zeros).
fn negates(x: &[f64], y: &[f64]) -> bool {
    x.iter().zip(y).all(|(&x, &y)| x == -y)
}
