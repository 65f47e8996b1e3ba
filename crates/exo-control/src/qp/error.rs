//! [`QpError`]: everything the QP layer reports, and [`PatternDefect`], what is wrong with a
//! pattern's entry. Display by hand: no_std, no allocation.

use super::status::QpStatus;

/// What is wrong with one entry of a [`QpPattern`](super::QpPattern).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PatternDefect {
    /// Row or column outside the matrix.
    OutOfRange,
    /// The same (row, col) listed twice.
    Duplicate,
    /// A P entry below the diagonal (P is given by its upper triangle).
    BelowDiagonal,
}

/// Everything the QP layer reports. No payload allocates; nothing here panics.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum QpError {
    /// The QP has no variables.
    NoVariables,
    /// One entry of a pattern is unusable.
    BadPattern {
        /// `"P"`, `"A_eq"` or `"A_in"`.
        matrix: &'static str,
        /// Position of the entry in the pattern's list.
        index: usize,
        /// Its row.
        row: usize,
        /// Its column.
        col: usize,
        /// What is wrong with it.
        defect: PatternDefect,
    },
    /// A value slice has the wrong length for the pattern.
    SizeMismatch {
        /// `"p"`, `"q"`, `"a_eq"`, `"b_eq"`, `"a_in"` or `"b_in"`.
        arg: &'static str,
        /// Length the pattern implies.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A value is NaN or infinite (an infinite bound is refused too: Clarabel caps bounds at
    /// its "infinity" only at setup, not on update; use a large finite bound instead).
    NonFinite {
        /// Which slice.
        arg: &'static str,
        /// Position in it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A setting is out of range.
    BadSetting {
        /// The [`QpSettings`](super::QpSettings) field.
        field: &'static str,
    },
    /// Clarabel refused the problem at setup or an update (its own message).
    Rejected(&'static str),
    /// The solve ended without a usable x: infeasible, out of iterations or time, numerical trouble.
    NotSolved {
        /// How it ended.
        status: QpStatus,
        /// Interior-point iterations run.
        iterations: u32,
    },
}

impl core::fmt::Display for QpError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            QpError::NoVariables => write!(f, "the QP has no variables (n = 0)"),
            QpError::BadPattern { matrix, index, row, col, defect } => {
                write!(f, "pattern of {matrix}: entry {index} at ({row}, {col}): {defect:?}")
            }
            QpError::SizeMismatch { arg, expected, got } => write!(f, "{arg}: expected {expected} values, got {got}"),
            QpError::NonFinite { arg, index, value } => write!(f, "{arg}[{index}] is not finite ({value})"),
            QpError::BadSetting { field } => write!(f, "setting {field} is out of range"),
            QpError::Rejected(why) => write!(f, "clarabel rejected the problem: {why}"),
            QpError::NotSolved { status, iterations } => {
                write!(f, "QP not solved: {status} after {iterations} iterations")
            }
        }
    }
}

impl core::error::Error for QpError {}
