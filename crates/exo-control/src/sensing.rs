//! From the raw sensor frame to the controller's [`Sensors`](crate::controller::Sensors), no_std
//! and allocation-free, so firmware forms the controller's input as the simulator does.
//!
//! - [`RawFrame`]: what the exo's sensors read at one tick (encoders, the drives' joint rates,
//!   the IMU's angles and rates, the feet's corner forces, the seat force, the stamp).
//! - [`BaseEstimator`]: the floating base's pose and twist from the leg kinematics and the feet
//!   anchored flat on the floor ([`Anchor`]), the IMU as a cross-check.

mod base;
mod frame;

pub use base::{Anchor, BaseEstimator, IMU_DISAGREEMENT_RAD};
pub use frame::RawFrame;
