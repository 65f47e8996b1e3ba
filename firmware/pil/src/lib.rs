//! exo-pil: the processor-in-the-loop replay, one no_std + alloc crate that the QEMU firmware
//! (`exo-pil-qemu`) and its host runner (`exo-pil-host`) both run, so the two sides execute the
//! same code over the same inputs and differ only in the processor.
//!
//! - [`record`]: the binary files the two sides exchange: the trace (each tick's `t` and raw
//!   sensor frame, as `exo-sim stand` records them in run.mcap), the torque file (each tick's
//!   command) and the firmware's measurements; little-endian, fixed-size records.
//! - [`replay`]: the controller built from a firmware image and run over the trace, one tick a
//!   record: `BaseEstimator::sensors` then `Controller::step`.
//! - [`compare`]: every tick's torques of one side against the other's.
#![no_std]
#![warn(missing_docs)]

extern crate alloc;

/// The controller crate both sides link (its no_std build).
pub use exo_control;

pub mod compare;
pub mod record;
pub mod replay;
