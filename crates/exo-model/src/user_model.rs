//! The exo-dynamics [`Model`] of a user.

use crate::error::ModelError;
use crate::generator::generate_urdf;
use crate::parameters::Parameters;
use crate::user::UserSpec;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

/// The floating-base model (DESIGN.md's 18 coordinates) of `user` on the exo: the sampled
/// user's URDF, loaded by exo-dynamics. Host side; allocates.
pub fn user_model(p: &Parameters, user: &UserSpec) -> Result<Model, ModelError> {
    let text = generate_urdf(p, user)?;
    Ok(Model::from_urdf_str(&text, Base::Floating)?)
}
