//! The plants the closed loop can drive, behind one trait ([`LoopPlant`]): the ideal plant
//! (bilateral contacts, the paper's simulator: [`ideal::IdealPlant`]) and the rapier plant
//! (unilateral Coulomb contacts that can slip and lift off: [`rapier::RapierPlant`]). Both take
//! the same [`Inputs`], report the same contact [`Wrenches`] layout and sensor [`Readings`],
//! and fail with the same [`BuildError`] and [`PlantError`].
//!
//! - [`error`]: the two error types;
//! - [`inputs`], [`wrenches`], [`readings`], [`violations`]: what both plants share;
//! - [`loop_plant`]: the trait, what a tick leaves ([`TickEnd`]) and the rapier slip record;
//! - [`kind`]: the choice between the plants;
//! - [`seat`]: the chair's seat both plants touch;
//! - [`ideal`], [`rapier`]: the plants.

pub mod error;
pub mod ideal;
pub mod inputs;
pub mod kind;
pub mod loop_plant;
pub mod rapier;
pub mod readings;
pub mod seat;
pub mod violations;
pub mod wrenches;

pub use error::{BuildError, PlantError};
pub use inputs::Inputs;
pub use kind::PlantKind;
pub use loop_plant::{LoopPlant, PlantOutput, Slip, TickEnd};
pub use readings::{FootSensors, Imu, Readings, CORNERS};
pub use seat::Seat;
pub use violations::Violations;
pub use wrenches::{ContactSet, Wrenches, GAMMA_LEN};
