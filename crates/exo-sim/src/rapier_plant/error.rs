//! What can go wrong building a [`super::RapierPlant`] or stepping it. Small and `Copy`, like
//! the ideal plant's [`crate::plant::PlantError`]: making one allocates nothing.

use exo_dynamics::DynError;

use crate::plant::BuildError;

/// Why a rapier plant could not be built or a call on it failed. A failed call leaves the
/// plant as it was (a failed [`super::RapierPlant::step`] may have advanced the engine part
/// way: see its docs).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RapierError {
    /// A setting is out of its range.
    #[error("rapier plant setting `{name}` = {value}: {rule}")]
    Setting {
        /// The setting's name (a field of [`super::RapierSettings`]).
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The model is not one the rapier plant can represent.
    #[error("rapier plant model: {what} (joint {joint})")]
    Model {
        /// What is wrong.
        what: &'static str,
        /// The model's joint index (1-based; 0: the model as a whole).
        joint: usize,
    },
    /// The model lacks a frame the plant needs (soles, sole corners, sitting point, torso top,
    /// IMU).
    #[error("rapier plant model has no frame `{0}`")]
    MissingFrame(&'static str),
    /// A frame the plant needs is on a body the plant cannot use (a sole corner off its
    /// sole's body, a frame on a virtual base body), or a sole's corners are collinear.
    #[error("rapier plant model: frame `{0}` is misplaced (off its sole's body, on a virtual base body, or collinear corners)")]
    FrameLayout(&'static str),
    /// rapier refused to join two bodies (the model's tree is not a tree).
    #[error("rapier refused the multibody joint of model joint {joint}")]
    Joint {
        /// The model's joint index.
        joint: usize,
    },
    /// An input has the wrong length.
    #[error("input `{arg}` has length {got}, expected {expected}")]
    Length {
        /// The input's name (`u`, `zeta`, `joint_torque`, `q`, `v`).
        arg: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An input holds a NaN or an infinity.
    #[error("input `{arg}` has a NaN or infinite entry at index {index}")]
    NonFinite {
        /// The input's name.
        arg: &'static str,
        /// The index of the first bad entry.
        index: usize,
    },
    /// A scalar argument is out of its range.
    #[error("argument `{arg}` = {value}: {rule}")]
    Argument {
        /// The argument's name.
        arg: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The base's Euler angles are singular (pitch = +-pi/2): its rates have no value.
    #[error("base pitch {pitch} rad is at the ZYX Euler singularity (+-pi/2) at t = {t} s")]
    EulerSingular {
        /// The pitch, rad.
        pitch: f64,
        /// The simulated time.
        t: f64,
    },
    /// The engine's state became non-finite or blew up (the base 100 m out, a rate over 1e3).
    #[error("the rapier state diverged (non-finite, the base over 100 m out or a rate over 1e3) at t = {t} s")]
    Diverged {
        /// The simulated time of the failed step.
        t: f64,
    },
    /// A dynamics call (kinematics for sensors and frames) failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] DynError),
}

impl From<BuildError> for RapierError {
    /// The sensor-layout errors of the shared force-sensor split.
    fn from(e: BuildError) -> Self {
        match e {
            BuildError::MissingFrame(name) => RapierError::MissingFrame(name),
            BuildError::SensorBody(name) | BuildError::SensorLayout(name) => RapierError::FrameLayout(name),
            BuildError::Model(d) => RapierError::Dynamics(d),
            _ => RapierError::Model { what: "the force-sensor layout could not be built", joint: 0 },
        }
    }
}
