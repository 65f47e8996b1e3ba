//! [`UserSpec`]: the user a model is made for.

use crate::error::ModelError;
use crate::parameter_file::TableUser;
use crate::parameters::Parameters;

/// A user: body mass and stature. The model's user segments scale with both (de Leva), the
/// exo's adjustable thigh and shank with the height; the exo's masses do not change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UserSpec {
    /// Body mass (kg).
    pub mass_kg: f64,
    /// Stature (m).
    pub height_m: f64,
}

impl UserSpec {
    /// Checks that both values are finite and inside the parameters' plausible ranges
    /// (`users.plausible_mass_kg`, `users.plausible_height_m`).
    pub fn check(&self, p: &Parameters) -> Result<(), ModelError> {
        let users = &p.file().users;
        for (field, value, [low, high]) in
            [("mass_kg", self.mass_kg, users.plausible_mass_kg), ("height_m", self.height_m, users.plausible_height_m)]
        {
            // Written so that a NaN fails too.
            if !(low <= value && value <= high) {
                return Err(ModelError::User { field, value, low, high });
            }
        }
        Ok(())
    }
}

impl From<&TableUser> for UserSpec {
    fn from(u: &TableUser) -> Self {
        Self { mass_kg: u.mass_kg, height_m: u.height_m }
    }
}
