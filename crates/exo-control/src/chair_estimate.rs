//! The chair height seen from a seated pose: how high the model's `sitting_point` is above
//! the mean of its soles, from the controller's own model and the state it reads (encoders,
//! IMU, the anchored feet). The controller is not told the chair; before lift-off it picks
//! its motion from this estimate (crate::library).

use exo_dynamics::{frame_placement, Data, DynError, Model};

/// Why no estimate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChairEstimateError {
    /// The model lacks a frame.
    #[error("the model has no frame '{0}'")]
    MissingFrame(&'static str),
    /// A kinematics call failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] DynError),
    /// The estimate is not a finite height.
    #[error("the seated state gives no finite chair height")]
    NotFinite,
}

/// The chair height (m) of the seated configuration `q` (18, DESIGN.md's order) on `model`.
pub fn chair_height(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64, ChairEstimateError> {
    let id = |name: &'static str| model.frame_id(name).ok_or(ChairEstimateError::MissingFrame(name));
    let (seat, r, l) = (id("sitting_point")?, id("r_sole")?, id("l_sole")?);
    let mut z = |f| frame_placement(model, data, q, f).map(|x| x.translation.z);
    let h = z(seat)? - 0.5 * (z(r)? + z(l)?);
    if h.is_finite() {
        Ok(h)
    } else {
        Err(ChairEstimateError::NotFinite)
    }
}
