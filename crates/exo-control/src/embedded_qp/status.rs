//! How an embedded solve ended ([`EmbeddedStatus`]) and what the embedded solver reports as
//! an error ([`EmbeddedQpError`]). Both are `Copy` and allocate nothing.

/// The outcome of [`EmbeddedQp::solve`](super::EmbeddedQp::solve).
///
/// Its classes are those of the Clarabel layer's `QpStatus` (`crate::qp`, std builds), which
/// converts from it: `Solved` -> `Solved`; `PrimalInfeasible` -> `PrimalInfeasible`;
/// `MaxIterations` -> `MaxIterations`; `NumericalError` -> `NumericalError`; `Unsolved` ->
/// `Unsolved`. There is no "almost" status (an active-set solution is exact for its working set)
/// and no dual infeasibility (P is positive definite, so the objective is bounded below).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
// u8 with `Unsolved` = 0: `EmbeddedQp::new_boxed` starts from zeroed memory.
#[repr(u8)]
pub enum EmbeddedStatus {
    /// No solve has run on the current data.
    Unsolved = 0,
    /// The KKT conditions hold to the settings' tolerances, and x meets every row.
    Solved,
    /// The rows admit no x: [`EmbeddedQp::certificate`](super::EmbeddedQp::certificate) gives
    /// y_in >= 0 and y_eq with A_in'y_in + A_eq'y_eq = 0 and b_in'y_in + b_eq'y_eq = -1.
    PrimalInfeasible,
    /// `max_iter` working-set changes ran out.
    MaxIterations,
    /// The end point failed the final feasibility check, or a certificate did not hold.
    NumericalError,
}

impl EmbeddedStatus {
    /// True when x is a solution.
    pub fn is_solved(self) -> bool {
        self == EmbeddedStatus::Solved
    }
}

impl core::fmt::Display for EmbeddedStatus {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(self, f)
    }
}

/// Everything the embedded solver reports. No payload allocates; nothing here panics.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum EmbeddedQpError {
    /// The dimensions exceed the fixed capacity, or there are no variables.
    Capacity {
        /// `"n"` or `"rows"` (m_eq + m_in).
        what: &'static str,
        /// The most allowed.
        max: usize,
        /// What was asked.
        got: usize,
    },
    /// A value slice has the wrong length.
    SizeMismatch {
        /// `"p"`, `"q"`, `"a_eq"`, `"b_eq"`, `"a_in"` or `"b_in"`.
        arg: &'static str,
        /// Length the dimensions imply.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// Which slice.
        arg: &'static str,
        /// Position in it.
        index: usize,
    },
    /// P is not (numerically) positive definite: its Cholesky factorisation broke down.
    NotPositiveDefinite {
        /// The column where it did.
        column: usize,
    },
    /// A setting is out of range.
    BadSetting {
        /// The [`EmbeddedSettings`](super::EmbeddedSettings) field.
        field: &'static str,
    },
    /// The solve ended without a solution.
    NotSolved {
        /// How it ended.
        status: EmbeddedStatus,
        /// Working-set changes made.
        iterations: u32,
    },
}

impl core::fmt::Display for EmbeddedQpError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EmbeddedQpError::Capacity { what, max, got } => write!(f, "{what} = {got} exceeds the capacity {max}"),
            EmbeddedQpError::SizeMismatch { arg, expected, got } => {
                write!(f, "{arg}: expected {expected} values, got {got}")
            }
            EmbeddedQpError::NonFinite { arg, index } => write!(f, "{arg}[{index}] is not finite"),
            EmbeddedQpError::NotPositiveDefinite { column } => {
                write!(f, "P is not positive definite (Cholesky breaks down at column {column})")
            }
            EmbeddedQpError::BadSetting { field } => write!(f, "setting {field} is out of range"),
            EmbeddedQpError::NotSolved { status, iterations } => {
                write!(f, "QP not solved: {status} after {iterations} iterations")
            }
        }
    }
}
