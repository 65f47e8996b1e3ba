//! exo-control: the real-time QP input-output controllers (SU, SP) and the hybrid
//! supervisor of the sit-to-stand motions (Mungai & Grizzle 2021, Sections IV and VI).
//!
//! The controller itself (to come, the exo-control issue) is `no_std`-friendly real-time
//! code. The `std` feature (on by default) adds [`motion`], the loader of the nominal
//! motions' MCAP files.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub use exo_dynamics;

pub mod bezier;
pub mod outputs;

#[cfg(feature = "std")]
pub mod motion;

// The QP layer needs std because Clarabel does (see the module docs).
#[cfg(feature = "std")]
pub mod qp;

// The controllers solve their QPs with `qp`, so they need std too.
#[cfg(feature = "std")]
pub mod controller;

#[cfg(feature = "std")]
pub use motion::{Motion, MotionError};
