//! [`ExoStatus`]: what every entry point returns, one stable code per kind of failure, and the
//! mapping of the Rust crates' typed errors onto it.
//!
//! The codes are the ABI: a code keeps its number for good; new kinds get new numbers. Their
//! ranges say what happened to the command `exo_step` writes:
//! - `0` and positive: the tick is reported, `out` is valid;
//! - `-1 ..= -4`: the caller's misuse of the entry point; nothing is written;
//! - `-5`: a scalar argument out of range; at a tick `out` is the safe command;
//! - `-10 ..= -19`: the image (only `exo_init` returns them);
//! - `-20 ..= -39`: a fault at this tick (or a refused build at init); at a tick `out` is the
//!   controller's safe command.

use exo_control::controller::ControlError;
use exo_control::image::ImageError;
use exo_control::plan::image::PlanImageError;
use exo_dynamics::model_image::ModelImageError;

/// What an entry point reports: `EXO_OK` (0), a warning (positive) or an error (negative).
pub type ExoStatus = i32;

/// Success: the tick ran and `out` is its command (`out->fault` may still name a degradation
/// the controller works around, e.g. a dead foot sensor while sitting).
pub const EXO_OK: ExoStatus = 0;
/// The previous tick overran the deadline given to `exo_init` (the caller's `last_tick_s`):
/// this tick is not computed, `out` is the controller's safe command (the last torques held,
/// within the torque bounds), and the controller resumes with the next call.
pub const EXO_DEADLINE_OVERRUN: ExoStatus = 1;

/// A pointer argument is NULL. Nothing is written.
pub const EXO_ERR_NULL_POINTER: ExoStatus = -1;
/// The controller buffer is not aligned to `exo_controller_align()` (or a frame or command
/// pointer not to 8 bytes). Nothing is written.
pub const EXO_ERR_MISALIGNED: ExoStatus = -2;
/// The controller buffer is shorter than `exo_controller_size()`. Nothing is written.
pub const EXO_ERR_BUFFER_TOO_SMALL: ExoStatus = -3;
/// The buffer holds no live controller: `exo_init` did not succeed on it, or `exo_drop` ran.
/// Nothing is written.
pub const EXO_ERR_NOT_INITIALISED: ExoStatus = -4;
/// A scalar argument is out of range: `deadline_s` of `exo_init` not > 0 (NaN included), or
/// `last_tick_s` of `exo_step` negative or NaN. At a tick `out` is the safe command.
pub const EXO_ERR_BAD_ARGUMENT: ExoStatus = -5;

/// Not an image this build reads: too short, bad magic, another format version, a bad section
/// table, or no model or motion section.
pub const EXO_ERR_IMAGE_FORMAT: ExoStatus = -10;
/// The image's CRC-32 does not match its bytes (a flipped bit, a partial flash write).
pub const EXO_ERR_IMAGE_CHECKSUM: ExoStatus = -11;
/// The image's model section is truncated or holds a value out of range.
pub const EXO_ERR_MODEL_SECTION: ExoStatus = -12;
/// The image's motion section is truncated or holds a value out of range.
pub const EXO_ERR_MOTION_SECTION: ExoStatus = -13;

/// The image reads, but its model and motion do not make a controller (a missing frame, not
/// the 18-coordinate exo model, contacts, polygons or knots the controller refuses).
pub const EXO_ERR_INCOMPATIBLE: ExoStatus = -20;
/// A reading (or `t`, or the stamp) is NaN or infinite. `out` is the safe command.
pub const EXO_ERR_NON_FINITE: ExoStatus = -21;
/// A reading is out of its plausible range (a joint far outside its limits, a rate above
/// 50 rad/s, a force above 1e5 N). `out` is the safe command.
pub const EXO_ERR_SENSOR_RANGE: ExoStatus = -22;
/// The frame's stamp is too old for the tick's `t`, after it, or before the previous frame's.
/// `out` is the safe command.
pub const EXO_ERR_STALE_SENSORS: ExoStatus = -23;
/// The readings contradict each other (an encoder jumping past its rate). `out` is the safe
/// command.
pub const EXO_ERR_INCONSISTENT_SENSORS: ExoStatus = -24;
/// The model terms failed at the measured state (a singular inertia matrix, dependent
/// contacts, a QP the controller could not set up). `out` is the safe command.
pub const EXO_ERR_NUMERICAL: ExoStatus = -25;
/// A Rust panic was caught (host builds only; none is expected): the controller is poisoned,
/// and every later `exo_step` returns this code with the safe command; `exo_drop` still frees.
pub const EXO_ERR_PANIC: ExoStatus = -30;
/// An error this version of the C ABI has no code for (a newer controller's). `out` is the
/// safe command.
pub const EXO_ERR_OTHER: ExoStatus = -31;

/// The code's name (`"EXO_ERR_IMAGE_CHECKSUM"`), a static NUL-terminated string; `"EXO_UNKNOWN"`
/// for a number that is no code. Never NULL.
#[no_mangle]
pub extern "C" fn exo_status_name(status: ExoStatus) -> *const core::ffi::c_char {
    let name: &'static core::ffi::CStr = match status {
        EXO_OK => c"EXO_OK",
        EXO_DEADLINE_OVERRUN => c"EXO_DEADLINE_OVERRUN",
        EXO_ERR_NULL_POINTER => c"EXO_ERR_NULL_POINTER",
        EXO_ERR_MISALIGNED => c"EXO_ERR_MISALIGNED",
        EXO_ERR_BUFFER_TOO_SMALL => c"EXO_ERR_BUFFER_TOO_SMALL",
        EXO_ERR_NOT_INITIALISED => c"EXO_ERR_NOT_INITIALISED",
        EXO_ERR_BAD_ARGUMENT => c"EXO_ERR_BAD_ARGUMENT",
        EXO_ERR_IMAGE_FORMAT => c"EXO_ERR_IMAGE_FORMAT",
        EXO_ERR_IMAGE_CHECKSUM => c"EXO_ERR_IMAGE_CHECKSUM",
        EXO_ERR_MODEL_SECTION => c"EXO_ERR_MODEL_SECTION",
        EXO_ERR_MOTION_SECTION => c"EXO_ERR_MOTION_SECTION",
        EXO_ERR_INCOMPATIBLE => c"EXO_ERR_INCOMPATIBLE",
        EXO_ERR_NON_FINITE => c"EXO_ERR_NON_FINITE",
        EXO_ERR_SENSOR_RANGE => c"EXO_ERR_SENSOR_RANGE",
        EXO_ERR_STALE_SENSORS => c"EXO_ERR_STALE_SENSORS",
        EXO_ERR_INCONSISTENT_SENSORS => c"EXO_ERR_INCONSISTENT_SENSORS",
        EXO_ERR_NUMERICAL => c"EXO_ERR_NUMERICAL",
        EXO_ERR_PANIC => c"EXO_ERR_PANIC",
        EXO_ERR_OTHER => c"EXO_ERR_OTHER",
        _ => c"EXO_UNKNOWN",
    };
    name.as_ptr()
}

/// The code of an image container error.
pub fn of_image(e: ImageError) -> ExoStatus {
    match e {
        ImageError::Checksum { .. } => EXO_ERR_IMAGE_CHECKSUM,
        _ => EXO_ERR_IMAGE_FORMAT,
    }
}

/// The code of a model section error.
pub fn of_model(_: ModelImageError) -> ExoStatus {
    EXO_ERR_MODEL_SECTION
}

/// The code of a motion section error.
pub fn of_plan(_: PlanImageError) -> ExoStatus {
    EXO_ERR_MOTION_SECTION
}

/// The code of a controller error, at init or at a tick.
pub fn of_control(e: ControlError) -> ExoStatus {
    match e {
        ControlError::NonFinite { .. } => EXO_ERR_NON_FINITE,
        ControlError::SensorOutOfRange { .. } => EXO_ERR_SENSOR_RANGE,
        ControlError::StaleSensors { .. } => EXO_ERR_STALE_SENSORS,
        ControlError::InconsistentSensors { .. } => EXO_ERR_INCONSISTENT_SENSORS,
        ControlError::MissingFrame { .. }
        | ControlError::ModelDof { .. }
        | ControlError::Contacts { .. }
        | ControlError::Polygon { .. }
        | ControlError::NoKnots
        | ControlError::BadSetting { .. } => EXO_ERR_INCOMPATIBLE,
        ControlError::SizeMismatch { .. }
        | ControlError::NotPositiveDefinite { .. }
        | ControlError::Dynamics(_)
        | ControlError::Outputs(_)
        | ControlError::Qp(_)
        | ControlError::NotSolved { .. } => EXO_ERR_NUMERICAL,
        _ => EXO_ERR_OTHER,
    }
}
