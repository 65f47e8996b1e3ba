//! Virtual constraints h0(q) = H0 q + sum coef q_i q_j (eq. 29), with J_h and Jdot_h qdot
//! (eq. 19-20), in fixed-capacity storage.

use alloc::vec::Vec;
use core::fmt;

use nalgebra::SMatrix;

use super::{check_state, OutputError, OutputTerms, MAX_OUTPUTS, NQ};

/// The most distinct quadratic terms a [`VirtualConstraints`] holds: one per output row and
/// unordered pair `i <= j` of coordinates (6 x 171 = 1026). Terms naming the same product are
/// merged, so no valid input exceeds it.
pub const MAX_QUADRATIC_TERMS: usize = MAX_OUTPUTS * NQ * (NQ + 1) / 2;

/// One quadratic term of h0: `h0[row] += coef * q[i] * q[j]` (also the motion file's,
/// `motion::QuadraticTerm`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadraticTerm {
    /// Output row (< ny).
    pub row: usize,
    /// First coordinate index (< 18).
    pub i: usize,
    /// Second coordinate index (< 18); `i == j` is a square.
    pub j: usize,
    /// Coefficient, output units per (coordinate units)^2.
    pub coef: f64,
}

/// Stored form of a term: `i <= j`, 16 bytes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    coef: f64,
    row: u8,
    i: u8,
    j: u8,
}

/// The virtual constraints of a domain (eq. 29): ny outputs h0(q) = H0 q + sum over the
/// quadratic terms of coef q_i q_j.
///
/// [`VirtualConstraints::evaluate`] writes, allocation-free, into an [`OutputTerms`]:
/// - h = H0 q + sum coef q_i q_j;
/// - J_h = H0 + per term coef q_j in column i and coef q_i in column j (2 coef q_i in column i
///   for a square);
/// - Jdot_h qdot = per term 2 coef qdot_i qdot_j: d/dt (J_h qdot) at fixed qdot, the same
///   expression for a square (i == j) as for a product;
/// - J_h qdot.
///
/// These are the pipeline's `virtual_constraints.h0`, `J_h` and `Jdot_h_v`
/// (`trajectories/exo_traj/virtual_constraints.py`).
#[derive(Clone, PartialEq)]
pub struct VirtualConstraints {
    ny: usize,
    h0: SMatrix<f64, MAX_OUTPUTS, NQ>,
    /// The quadratic terms, merged (at most [`MAX_QUADRATIC_TERMS`]).
    terms: Vec<Term>,
}

impl fmt::Debug for VirtualConstraints {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("VirtualConstraints")
            .field("ny", &self.ny)
            .field("h0", &self.h0.rows(0, self.ny))
            .field("quadratic", &self.terms.as_slice())
            .finish()
    }
}

impl VirtualConstraints {
    /// Virtual constraints from the rows of H0 (ny rows of 18, 1 <= ny <= [`MAX_OUTPUTS`]) and
    /// a list of quadratic terms. Terms on the same product (`(row, i, j)` or `(row, j, i)`)
    /// are summed and exact zeros dropped. Allocates the terms (exactly as many as kept).
    pub fn new(h0: &[[f64; NQ]], quadratic: &[QuadraticTerm]) -> Result<Self, OutputError> {
        let ny = h0.len();
        if ny == 0 || ny > MAX_OUTPUTS {
            return Err(OutputError::OutputCount { got: ny });
        }
        let capacity = quadratic.len().min(MAX_QUADRATIC_TERMS);
        let mut vc = VirtualConstraints { ny, h0: SMatrix::zeros(), terms: Vec::with_capacity(capacity) };
        for (r, row) in h0.iter().enumerate() {
            if row.iter().any(|v| !v.is_finite()) {
                return Err(OutputError::NonFinite { arg: "h0", index: r });
            }
            for (c, &v) in row.iter().enumerate() {
                vc.h0[(r, c)] = v;
            }
        }
        for (n, t) in quadratic.iter().enumerate() {
            for (field, index, bound) in [("row", t.row, ny), ("i", t.i, NQ), ("j", t.j, NQ)] {
                if index >= bound {
                    return Err(OutputError::TermIndex { term: n, field, index, bound });
                }
            }
            if !t.coef.is_finite() {
                return Err(OutputError::NonFinite { arg: "quadratic", index: n });
            }
            // Indices below 18 and 6 fit in u8.
            let (i, j) = (t.i.min(t.j) as u8, t.i.max(t.j) as u8);
            let row = t.row as u8;
            let used = vc.terms.len();
            match vc.terms.iter_mut().find(|s| s.row == row && s.i == i && s.j == j) {
                Some(s) => s.coef += t.coef,
                None if used == MAX_QUADRATIC_TERMS => return Err(OutputError::TooManyTerms { got: used + 1 }),
                None => vc.terms.push(Term { coef: t.coef, row, i, j }),
            }
        }
        // Drop the terms that cancelled (or were given as zero).
        vc.terms.retain(|t| t.coef != 0.0);
        vc.terms.shrink_to_fit();
        Ok(vc)
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// H0 (ny x 18) in its padded `MAX_OUTPUTS x 18` storage (rows past ny are zero).
    pub fn h0_padded(&self) -> &SMatrix<f64, MAX_OUTPUTS, NQ> {
        &self.h0
    }

    /// The quadratic terms as stored: merged, `i <= j`, no zeros.
    pub fn quadratic_terms(&self) -> impl ExactSizeIterator<Item = QuadraticTerm> + '_ {
        self.terms.iter().map(|t| QuadraticTerm { row: t.row as usize, i: t.i as usize, j: t.j as usize, coef: t.coef })
    }

    /// Evaluates h0(q), J_h(q), Jdot_h(q, qdot) qdot and J_h qdot into `out` (eq. 19-20).
    /// `q` and `qdot` must have 18 finite entries. Allocation-free; on error `out` is untouched.
    pub fn evaluate(&self, q: &[f64], qdot: &[f64], out: &mut OutputTerms) -> Result<(), OutputError> {
        check_state("q", q)?;
        check_state("qdot", qdot)?;
        out.reset(self.ny);
        for r in 0..self.ny {
            let mut h = 0.0;
            for (c, &qc) in q.iter().enumerate() {
                let a = self.h0[(r, c)];
                h += a * qc;
                out.jacobian[(r, c)] = a;
            }
            out.h[r] = h;
        }
        for t in &self.terms {
            let (r, i, j, c) = (t.row as usize, t.i as usize, t.j as usize, t.coef);
            out.h[r] += c * q[i] * q[j];
            out.jacobian[(r, i)] += c * q[j];
            out.jacobian[(r, j)] += c * q[i];
            out.jdot_qdot[r] += 2.0 * c * qdot[i] * qdot[j];
        }
        out.finish_rate(qdot);
        Ok(())
    }
}
