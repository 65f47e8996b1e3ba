//! What can be wrong with a parameter file or a user.

use exo_dynamics::urdf::UrdfError;

/// A parameter file that cannot be used, naming the file and the field at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParametersError {
    /// The file could not be read.
    #[error("cannot read model parameters {path}: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not JSON of the expected layout (a missing, unknown or mistyped field).
    #[error("model parameters {path}: field `{field}`: {message}")]
    Layout {
        /// The path given.
        path: String,
        /// The JSON path of the field, e.g. `exo.thigh.motor.mass_kg` (`.` for the document).
        field: String,
        /// What serde found.
        message: String,
    },
    /// The file's layout version is not the one this crate reads.
    #[error("model parameters {path}: format_version {found}, this reader knows {expected}")]
    FormatVersion {
        /// The path given.
        path: String,
        /// The file's.
        found: u32,
        /// This crate's.
        expected: u32,
    },
    /// A value is out of its range (non-finite, negative mass, implausible height, ...).
    #[error("model parameters {path}: field `{field}` = {value}: {problem}")]
    Value {
        /// The path given.
        path: String,
        /// The JSON path of the field, e.g. `users.table[2].height_m`.
        field: String,
        /// The value found, as text.
        value: String,
        /// The rule it breaks.
        problem: &'static str,
    },
}

/// A user the model cannot be made for, or a model exo-dynamics refuses.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The user's mass or height is non-finite or outside the parameters' plausible range.
    #[error("user {field} = {value}: outside the plausible {low}-{high} (model parameters, users)")]
    User {
        /// `mass_kg` or `height_m`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The range's low end.
        low: f64,
        /// The range's high end.
        high: f64,
    },
    /// exo-dynamics refused the generated URDF (a bug of the generator if it ever happens).
    #[error("the generated URDF does not load: {0}")]
    Urdf(#[from] UrdfError),
}
