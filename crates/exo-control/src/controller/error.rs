//! [`ControlError`]: everything the controllers report. Small, `Copy`, no heap payloads; its
//! `Display` by hand (no_std).

use exo_dynamics::DynError;

use crate::outputs::OutputError;
use crate::qp::{QpError, QpStatus};

/// What went wrong building or running a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// An argument has the wrong length.
    SizeMismatch {
        /// The argument (`"q"`, `"qdot"`, `"command"`).
        arg: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An input holds a NaN or an infinity.
    NonFinite {
        /// The argument (`"t"`, `"q"`, `"qdot"`, `"command"`).
        arg: &'static str,
        /// The index of the first bad entry.
        index: usize,
    },
    /// A sensor reading is out of its plausible range (a joint far outside its limits, a rate
    /// or a force too large to be real).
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
    StaleSensors {
        /// When the readings were taken, s.
        stamp: f64,
        /// The tick's time, s.
        t: f64,
    },
    /// The watchdog found readings that contradict each other: `"encoder"` (q index `index`
    /// moved by `value` rad more than its rates explain) or `"foot"` (foot `index`, 0 right,
    /// 1 left, reads nothing while the controller's solution puts `value` N on it).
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
    MissingFrame {
        /// The frame's name.
        name: &'static str,
    },
    /// The model's coordinates are not the 18 of `EXO_JOINT_ORDER`.
    ModelDof {
        /// The model's nv.
        got: usize,
    },
    /// The domain's contacts are not a prefix-ordered subset the controller handles
    /// (Gamma order: right foot, left foot, then optionally the chair).
    Contacts {
        /// What is wrong.
        problem: &'static str,
    },
    /// The domain's support polygon is unusable (fewer than 3 vertices, too many, not finite,
    /// not strictly convex and counter-clockwise).
    Polygon {
        /// What is wrong.
        problem: &'static str,
    },
    /// The domain has no knots (no feedforward u*, zeta*).
    NoKnots,
    /// A setting (or a meta value used as one) is out of range.
    BadSetting {
        /// The field.
        field: &'static str,
    },
    /// A matrix that must be positive definite is not (its Cholesky factorisation failed):
    /// `"D"` (the inertia matrix) or `"J D^-1 J^T"` (the contacts are not independent).
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
    },
    /// A dynamics call failed.
    Dynamics(DynError),
    /// The outputs layer (virtual constraints, Bezier, gains) failed.
    Outputs(OutputError),
    /// The QP layer refused the pattern, the settings or the data.
    Qp(QpError),
    /// The QP was not solved (infeasible, out of iterations, numerical trouble).
    /// (The domain controllers fall back instead of returning it; the raw QP layer returns it.)
    NotSolved {
        /// How the solve ended.
        status: QpStatus,
        /// Interior-point iterations run.
        iterations: u32,
    },
}

impl core::fmt::Display for ControlError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControlError::SizeMismatch { arg, got, expected } => {
                write!(f, "argument `{arg}` has length {got}, expected {expected}")
            }
            ControlError::NonFinite { arg, index } => {
                write!(f, "argument `{arg}` has a NaN or infinite entry at index {index}")
            }
            ControlError::SensorOutOfRange { arg, index, value } => {
                write!(f, "sensor `{arg}` index {index} reads {value}, out of range")
            }
            ControlError::StaleSensors { stamp, t } => {
                write!(f, "sensor frame stamped {stamp} s is stale or out of order at t = {t} s")
            }
            ControlError::InconsistentSensors { check, index, value } => {
                write!(f, "inconsistent sensors: {check} check, index {index}, value {value}")
            }
            ControlError::MissingFrame { name } => write!(f, "the model has no frame `{name}`"),
            ControlError::ModelDof { got } => {
                write!(f, "the model has {got} velocities, the controller needs 18 (EXO_JOINT_ORDER)")
            }
            ControlError::Contacts { problem } => write!(f, "domain contacts: {problem}"),
            ControlError::Polygon { problem } => write!(f, "support polygon: {problem}"),
            ControlError::NoKnots => write!(f, "the domain has no knots"),
            ControlError::BadSetting { field } => write!(f, "setting {field} is out of range"),
            ControlError::NotPositiveDefinite { matrix } => write!(f, "{matrix} is not positive definite"),
            ControlError::Dynamics(e) => write!(f, "dynamics: {e}"),
            ControlError::Outputs(e) => write!(f, "outputs: {e}"),
            ControlError::Qp(e) => write!(f, "QP: {e}"),
            ControlError::NotSolved { status, iterations } => {
                write!(f, "QP not solved: {status} after {iterations} iterations")
            }
        }
    }
}

impl core::error::Error for ControlError {}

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
