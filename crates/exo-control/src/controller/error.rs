//! [`ControlError`]: everything the controllers report. Small, `Copy`, no heap payloads.

use exo_dynamics::DynError;

use crate::outputs::OutputError;
use crate::qp::{QpError, QpStatus};

/// What went wrong building or running a controller.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// An argument has the wrong length.
    #[error("argument `{arg}` has length {got}, expected {expected}")]
    SizeMismatch {
        /// The argument (`"q"`, `"qdot"`, `"command"`).
        arg: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An input holds a NaN or an infinity.
    #[error("argument `{arg}` has a NaN or infinite entry at index {index}")]
    NonFinite {
        /// The argument (`"t"`, `"q"`, `"qdot"`, `"command"`).
        arg: &'static str,
        /// The index of the first bad entry.
        index: usize,
    },
    /// A sensor reading is out of its plausible range (a joint far outside its limits, a rate
    /// or a force too large to be real).
    #[error("sensor `{arg}` index {index} reads {value}, out of range")]
    SensorOutOfRange {
        /// The reading (`"q"`, `"qdot"`, `"foot_forces"`; the seat force is the last
        /// `foot_forces` index + 1).
        arg: &'static str,
        /// Its index.
        index: usize,
        /// The value read.
        value: f64,
    },
    /// The sensor frame is stale: stamped more than the watchdog's age limit before the tick,
    /// after it, or before the previous frame (out of order).
    #[error("sensor frame stamped {stamp} s is stale or out of order at t = {t} s")]
    StaleSensors {
        /// When the readings were taken, s.
        stamp: f64,
        /// The tick's time, s.
        t: f64,
    },
    /// The watchdog found readings that contradict each other: `"encoder"` (q index `index`
    /// moved by `value` rad more than its rates explain) or `"foot"` (foot `index`, 0 right,
    /// 1 left, reads nothing while the controller's solution puts `value` N on it).
    #[error("inconsistent sensors: {check} check, index {index}, value {value}")]
    InconsistentSensors {
        /// Which check: `"encoder"` or `"foot"`.
        check: &'static str,
        /// The q index (encoder) or the foot (0 right, 1 left).
        index: usize,
        /// The unexplained motion, rad, or the expected foot force, N.
        value: f64,
    },
    /// The model lacks a frame the controller needs (`r_sole`, `l_sole`, `sitting_point`,
    /// `torso_top`), or is not the 18-coordinate exo model.
    #[error("the model has no frame `{name}`")]
    MissingFrame {
        /// The frame's name.
        name: &'static str,
    },
    /// The model's coordinates are not the 18 of `EXO_JOINT_ORDER`.
    #[error("the model has {got} velocities, the controller needs 18 (EXO_JOINT_ORDER)")]
    ModelDof {
        /// The model's nv.
        got: usize,
    },
    /// The domain's contacts are not a prefix-ordered subset the controller handles
    /// (Gamma order: right foot, left foot, then optionally the chair).
    #[error("domain contacts: {problem}")]
    Contacts {
        /// What is wrong.
        problem: &'static str,
    },
    /// The domain's support polygon is unusable (fewer than 3 vertices, too many, not finite,
    /// not strictly convex and counter-clockwise).
    #[error("support polygon: {problem}")]
    Polygon {
        /// What is wrong.
        problem: &'static str,
    },
    /// The domain has no knots (no feedforward u*, zeta*).
    #[error("the domain has no knots")]
    NoKnots,
    /// A setting (or a meta value used as one) is out of range.
    #[error("setting {field} is out of range")]
    BadSetting {
        /// The field.
        field: &'static str,
    },
    /// A matrix that must be positive definite is not (its Cholesky factorisation failed):
    /// `"D"` (the inertia matrix) or `"J D^-1 J^T"` (the contacts are not independent).
    #[error("{matrix} is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
    },
    /// A dynamics call failed.
    #[error("dynamics: {0}")]
    Dynamics(DynError),
    /// The outputs layer (virtual constraints, Bezier, gains) failed.
    #[error("outputs: {0}")]
    Outputs(OutputError),
    /// The QP layer refused the pattern, the settings or the data.
    #[error("QP: {0}")]
    Qp(QpError),
    /// The QP was not solved (infeasible, out of iterations, numerical trouble).
    /// (The domain controllers fall back instead of returning it; the raw QP layer returns it.)
    #[error("QP not solved: {status} after {iterations} iterations")]
    NotSolved {
        /// How the solve ended.
        status: QpStatus,
        /// Interior-point iterations run.
        iterations: u32,
    },
}

impl From<DynError> for ControlError {
    fn from(e: DynError) -> Self {
        ControlError::Dynamics(e)
    }
}

impl From<OutputError> for ControlError {
    fn from(e: OutputError) -> Self {
        ControlError::Outputs(e)
    }
}

impl From<QpError> for ControlError {
    fn from(e: QpError) -> Self {
        match e {
            QpError::NotSolved { status, iterations } => ControlError::NotSolved { status, iterations },
            e => ControlError::Qp(e),
        }
    }
}

/// Checks a state-like argument: `expected` long and finite.
pub(crate) fn check_finite(arg: &'static str, x: &[f64], expected: usize) -> Result<(), ControlError> {
    if x.len() != expected {
        return Err(ControlError::SizeMismatch { arg, expected, got: x.len() });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(ControlError::NonFinite { arg, index }),
        None => Ok(()),
    }
}
