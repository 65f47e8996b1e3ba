//! What can go wrong building a [`super::Plant`] ([`BuildError`]) or stepping it
//! ([`PlantError`]). Stepping errors are small and `Copy`: making one allocates nothing.

use exo_dynamics::urdf::UrdfError;
use exo_dynamics::DynError;

/// Why a plant could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BuildError {
    /// The plant's URDF did not load.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The model is not the exo-system's (joint order, sizes), or a dynamics call failed.
    #[error("plant model: {0}")]
    Model(#[from] DynError),
    /// The model lacks a frame the plant needs (soles, sensors, sitting point, torso top, IMU).
    #[error("plant model has no frame `{0}`")]
    MissingFrame(&'static str),
    /// A sole's force-sensor frame is not on the body of the sole.
    #[error("force-sensor frame `{0}` is not on the body of its sole")]
    SensorBody(&'static str),
    /// A sole's four force sensors cannot reproduce Fz, Mx, My (corners collinear).
    #[error("the force sensors under `{0}` are collinear: they cannot reproduce Fz, Mx and My")]
    SensorLayout(&'static str),
    /// A setting is out of its range.
    #[error("plant setting `{name}` = {value}: {rule}")]
    Setting {
        /// The setting's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
}

/// Why a plant call failed. The plant's state is left as it was before the call.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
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
    /// A scalar argument is out of its range (a duration, a time).
    #[error("argument `{arg}` = {value}: {rule}")]
    Argument {
        /// The argument's name.
        arg: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The constrained dynamics have no unique solution: the mass matrix is not positive
    /// definite, or the active contacts' Jacobian has lost rank (the KKT matrix is singular).
    #[error("singular constrained dynamics at t = {t} s: {what}")]
    Singular {
        /// Which factor failed.
        what: &'static str,
        /// The simulated time.
        t: f64,
    },
    /// The integration produced a NaN or an infinity.
    #[error("the state became non-finite at t = {t} s")]
    Diverged {
        /// The simulated time of the failed step.
        t: f64,
    },
    /// A dynamics call failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] DynError),
}
