//! The error type of the outputs layer and the Bezier outputs: small, `Copy`, no heap.

use core::fmt;

use exo_dynamics::DynError;

/// What is wrong with an output set, a Bezier curve, their inputs or their use together.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum OutputError {
    /// An argument has the wrong length.
    SizeMismatch {
        /// The argument (`"q"`, `"qdot"`, `"h0"`, `"coefficients[2]"`...).
        arg: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An input holds a NaN or an infinity.
    NonFinite {
        /// The argument.
        arg: &'static str,
        /// The index of the first bad entry (for a matrix or a list of rows: the row).
        index: usize,
    },
    /// More (or fewer) outputs than an output set can have (1 to [`super::MAX_OUTPUTS`]).
    OutputCount {
        /// The number of outputs given.
        got: usize,
    },
    /// A quadratic term names an output row or a coordinate that does not exist.
    TermIndex {
        /// The term's position in the list given.
        term: usize,
        /// `"row"`, `"i"` or `"j"`.
        field: &'static str,
        /// The index given.
        index: usize,
        /// The bound it must stay below.
        bound: usize,
    },
    /// More distinct quadratic terms than [`super::MAX_QUADRATIC_TERMS`] (cannot happen for
    /// valid indices: the bound counts every distinct product).
    TooManyTerms {
        /// The number of distinct terms.
        got: usize,
    },
    /// A Bezier degree out of range (1 to [`crate::bezier::MAX_BEZIER_DEGREE`]; re-anchoring
    /// needs at least 2).
    BezierDegree {
        /// The degree given.
        degree: usize,
        /// The smallest degree allowed here.
        min: usize,
        /// The largest degree allowed.
        max: usize,
    },
    /// A Bezier duration that is not a positive finite number.
    Duration {
        /// The duration given, s.
        duration: f64,
    },
    /// Two things used together have different numbers of outputs (e.g. the output set and the
    /// desired outputs of a tracking error).
    OutputsDiffer {
        /// What is compared (`"desired"`, `"h0"`...).
        arg: &'static str,
        /// The number of outputs required.
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// A tracking gain that is not positive and finite (eq. 18 needs Kp > 0, Kd > 0).
    Gain {
        /// `"kp"` or `"kd"`.
        gain: &'static str,
        /// The output.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A dynamics call (centre of mass, its Jacobian, its `Jdot qdot`) failed.
    Dynamics(DynError),
}

impl From<DynError> for OutputError {
    fn from(e: DynError) -> Self {
        OutputError::Dynamics(e)
    }
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutputError::SizeMismatch { arg, expected, got } => {
                write!(f, "argument `{arg}` has length {got}, expected {expected}")
            }
            OutputError::NonFinite { arg, index } => {
                write!(f, "argument `{arg}` has a NaN or infinite entry at index {index}")
            }
            OutputError::OutputCount { got } => {
                write!(f, "{got} outputs: an output set has 1 to {} outputs", super::MAX_OUTPUTS)
            }
            OutputError::TermIndex { term, field, index, bound } => {
                write!(f, "quadratic term {term}: {field} = {index} is not below {bound}")
            }
            OutputError::TooManyTerms { got } => {
                write!(f, "{got} distinct quadratic terms, at most {} fit", super::MAX_QUADRATIC_TERMS)
            }
            OutputError::BezierDegree { degree, min, max } => {
                write!(f, "Bezier degree {degree}: must be between {min} and {max} here")
            }
            OutputError::Duration { duration } => {
                write!(f, "Bezier duration {duration} s: must be positive and finite")
            }
            OutputError::OutputsDiffer { arg, expected, got } => {
                write!(f, "`{arg}` has {got} outputs, the output set has {expected}")
            }
            OutputError::Gain { gain, index, value } => {
                write!(f, "gain {gain}[{index}] = {value}: must be positive and finite")
            }
            OutputError::Dynamics(e) => write!(f, "dynamics: {e}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for OutputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            OutputError::Dynamics(e) => Some(e),
            _ => None,
        }
    }
}
