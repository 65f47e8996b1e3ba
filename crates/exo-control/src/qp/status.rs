//! [`QpStatus`]: how a solve ended, in the same classes on every backend.

use crate::embedded_qp::EmbeddedStatus;

/// How a solve ended: Clarabel's `SolverStatus` (std builds) or the embedded solver's
/// [`EmbeddedStatus`], in exo's own type.
///
/// Only [`Solved`](QpStatus::Solved) and [`AlmostSolved`](QpStatus::AlmostSolved) carry a usable
/// x ([`is_usable`](QpStatus::is_usable)); `QpSolver::solve` turns every other status
/// into [`QpError::NotSolved`](super::QpError::NotSolved).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum QpStatus {
    /// No solve has run yet.
    Unsolved,
    /// Converged to the full tolerances of [`QpSettings`](super::QpSettings).
    Solved,
    /// Converged to Clarabel's reduced ("almost") tolerances only. Clarabel reports this also
    /// when it hit `max_iter`, the time limit or a numerical failure at an iterate that meets
    /// the reduced tolerances, so a capped solve can end here rather than in `MaxIterations`.
    AlmostSolved,
    /// The constraints admit no x (Clarabel found a certificate of primal infeasibility).
    PrimalInfeasible,
    /// As `PrimalInfeasible`, to reduced accuracy.
    AlmostPrimalInfeasible,
    /// The objective is unbounded below on the feasible set (a certificate of dual infeasibility).
    DualInfeasible,
    /// As `DualInfeasible`, to reduced accuracy.
    AlmostDualInfeasible,
    /// `max_iter` interior-point iterations ran out and the last iterate misses even the
    /// reduced tolerances.
    MaxIterations,
    /// The time limit ran out, likewise.
    MaxTime,
    /// The KKT factorisation or the cone scaling failed (also: Clarabel's callback status,
    /// which cannot arise since no callback is installed).
    NumericalError,
    /// Clarabel stopped for lack of progress.
    InsufficientProgress,
}

impl QpStatus {
    /// True when x is a solution (full or reduced accuracy).
    pub fn is_usable(self) -> bool {
        matches!(self, QpStatus::Solved | QpStatus::AlmostSolved)
    }

    /// True for the (almost) primal- or dual-infeasible statuses.
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            QpStatus::PrimalInfeasible
                | QpStatus::AlmostPrimalInfeasible
                | QpStatus::DualInfeasible
                | QpStatus::AlmostDualInfeasible
        )
    }
}

/// The embedded solver's outcome in the same classes as Clarabel's (`embedded_qp`'s docs).
impl From<EmbeddedStatus> for QpStatus {
    fn from(s: EmbeddedStatus) -> Self {
        match s {
            EmbeddedStatus::Unsolved => QpStatus::Unsolved,
            EmbeddedStatus::Solved => QpStatus::Solved,
            EmbeddedStatus::PrimalInfeasible => QpStatus::PrimalInfeasible,
            EmbeddedStatus::MaxIterations => QpStatus::MaxIterations,
            EmbeddedStatus::NumericalError => QpStatus::NumericalError,
        }
    }
}

impl core::fmt::Display for QpStatus {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(self, f)
    }
}
