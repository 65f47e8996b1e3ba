//! exo-control: the real-time QP input-output controllers (SU, SP) and the hybrid
//! supervisor of the sit-to-stand motions (Mungai & Grizzle 2021, Sections IV and VI).
//!
//! NOTE: filled by the exo-control issue; today it only fixes the crate's place in the
//! workspace (it depends on exo-dynamics, nothing above it).
#![no_std]
#![warn(missing_docs)]

pub use exo_dynamics;
