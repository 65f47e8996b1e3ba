//! Nominal motions from the MCAP files the Python pipeline writes (`trajectories/`, format
//! in `trajectories/README.md`, section "MCAP motion files").
//!
//! [`Motion::load`] reads a whole file ([`Motion::from_bytes`] its bytes), checks it and returns
//! its meta data and its domains, each with its knots, virtual constraints and Bezier fit. Any
//! defect is a [`MotionError`] naming the file, the channel, the message index and the field.
//! These are the format's only checks: the Python pipeline reads and writes through them (the
//! exo wheel's `exo.Motion`).
//!
//! ```no_run
//! use exo_control::motion::Motion;
//! let motion = Motion::load("trajectories/motions/chair_to_stand.mcap")?;
//! motion.check_urdf("assets/urdf/exo_nominal.urdf")?;
//! for d in &motion.domains {
//!     println!("{}: {} knots over {} s", d.name, d.knots.len(), d.duration);
//! }
//! # Ok::<(), exo_control::motion::MotionError>(())
//! ```
//!
//! The parts: the format's names and numbers ([`mod@format`]), the errors ([`error`]), the
//! checked records ([`meta`], [`domain`]; their contacts, guards, polygons and friction are the
//! core's [`crate::contact`] and [`crate::plan`]), the loader ([`loader`]) and the
//! [`crate::plan::Plan`] it fills ([`plan`]); the loader reads through private modules: the
//! MCAP records (`records`), the JSON numbers (`json`), the messages as serde sees them (`wire`)
//! and their checks (`at`, `checks`).
#![deny(clippy::indexing_slicing)]

mod at;
mod checks;
pub mod domain;
pub mod error;
pub mod format;
mod json;
pub mod loader;
pub mod meta;
pub mod plan;
mod records;
mod wire;

pub use domain::{Bezier, Domain, Knot, VirtualConstraints};
pub use error::MotionError;
pub use format::*;
pub use loader::{sha256_hex, Motion};
pub use meta::{Feet, Meta, Solver, UrdfRef, User};
