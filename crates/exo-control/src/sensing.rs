//! From the raw sensor frame to the controller's [`Sensors`](crate::controller::Sensors), no_std
//! and allocation-free, so firmware forms the controller's input as the simulator does.
//!
//! - [`RawFrame`]: what the exo's sensors read at one tick (encoders, the drives' joint rates,
//!   the IMU's angles and rates, the feet's corner forces, the seat force, the stamp).
//! - [`BaseEstimator`]: the floating base's position and velocity, which no sensor reads, from
//!   the leg kinematics and the feet anchored on the floor.

mod base;
mod frame;

pub use base::BaseEstimator;
pub use frame::RawFrame;
