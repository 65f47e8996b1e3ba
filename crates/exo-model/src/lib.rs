//! The exo + user models of any user, from `assets/model_parameters.json`.
//!
//! The file holds every number of the models (assets/README.md gives their sources);
//! `assets/generate.py` reads it to write the committed URDFs of the paper's Table 1 users, and
//! this crate reads it to write the same text ([`table_urdf`], byte for byte on one machine)
//! and the URDF and exo-dynamics [`Model`](exo_dynamics::Model) of a sampled user
//! ([`generate_urdf`], [`user_model`]), so a Monte-Carlo campaign needs no Python.
//!
//! ```
//! use exo_model::{user_model, Parameters, UserSpec};
//! let p = Parameters::bundled().unwrap();
//! let model = user_model(&p, &UserSpec { mass_kg: 62.0, height_m: 1.58 }).unwrap();
//! assert!((model.total_mass() - (62.0 + p.exo_mass_kg())).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

pub mod error;
mod exo_lengths;
mod exo_solids;
pub mod generator;
mod model_tree;
pub mod parameter_file;
pub mod parameters;
pub mod python_float;
mod solids;
mod standing;
mod urdf_text;
pub mod user;
pub mod user_model;
mod validation;

pub use error::{ModelError, ParametersError};
pub use exo_lengths::SoleSize;
pub use generator::{generate_urdf, named_urdf, table_urdf};
pub use parameters::Parameters;
pub use user::UserSpec;
pub use user_model::user_model;
