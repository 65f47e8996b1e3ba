//! The URDF of a user, as generate.py writes it.

use crate::error::ModelError;
use crate::model_tree::build;
use crate::parameter_file::TableUser;
use crate::parameters::Parameters;
use crate::python_float::general;
use crate::urdf_text::write_urdf;
use crate::user::UserSpec;

/// The URDF text of a sampled user (robot name and title `users.sampled` of the parameters):
/// what `python3 assets/generate.py --user MASS HEIGHT` prints.
pub fn generate_urdf(p: &Parameters, user: &UserSpec) -> Result<String, ModelError> {
    let naming = &p.file().users.sampled;
    named_urdf(p, user, &naming.stem, &naming.title)
}

/// The URDF text of a Table 1 user: what generate.py writes to `assets/urdf/<stem>.urdf`.
pub fn table_urdf(p: &Parameters, user: &TableUser) -> Result<String, ModelError> {
    named_urdf(p, &UserSpec::from(user), &user.stem, &user.title)
}

/// The URDF text of `user`, its robot named `stem`, its header naming `title`.
pub fn named_urdf(p: &Parameters, user: &UserSpec, stem: &str, title: &str) -> Result<String, ModelError> {
    user.check(p)?;
    let tree = build(p.file(), stem, user.mass_kg, user.height_m, p.sole());
    let header = format!("Atalante-class exo + {title} ({} kg, {} m)", general(user.mass_kg), general(user.height_m));
    Ok(write_urdf(&tree, &header, &p.file().materials))
}
