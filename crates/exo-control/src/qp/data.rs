//! What a QP backend is given and gives back: the values of one QP in its pattern's order
//! ([`QpData`]) and a solution borrowed from the solver ([`QpSolution`]).

use super::status::QpStatus;

/// The values of one QP, each slice in its pattern's order (see [`QpPattern`](super::QpPattern)).
///
/// Lengths: `p` = `nnz_p`, `q` = `n`, `a_eq` = `nnz_a_eq`, `b_eq` = `m_eq`, `a_in` = `nnz_a_in`,
/// `b_in` = `m_in`. Every value must be finite (checked); P must be positive semidefinite
/// (not checked: Clarabel then reports a status, typically `DualInfeasible` or a numerical one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpData<'a> {
    /// P's upper-triangle values.
    pub p: &'a [f64],
    /// The linear cost q.
    pub q: &'a [f64],
    /// A_eq's values.
    pub a_eq: &'a [f64],
    /// The equality right-hand side b_eq.
    pub b_eq: &'a [f64],
    /// A_in's values.
    pub a_in: &'a [f64],
    /// The inequality bound b_in (`A_in x <= b_in`).
    pub b_in: &'a [f64],
}

/// A solution: borrowed from the solver until the next update or solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpSolution<'a> {
    /// The minimiser x (length n).
    pub x: &'a [f64],
    /// Multipliers of the equality rows (length m_eq), with P x + q + A_eq' y_eq + A_in' y_in = 0.
    pub y_eq: &'a [f64],
    /// Multipliers of the inequality rows (length m_in, each >= 0).
    pub y_in: &'a [f64],
    /// [`QpStatus::Solved`] or [`QpStatus::AlmostSolved`].
    pub status: QpStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// 1/2 x'Px + q'x at x.
    pub objective: f64,
}
