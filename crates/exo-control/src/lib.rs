//! exo-control: the real-time QP input-output controllers (SU, SP) and the hybrid
//! supervisor of the sit-to-stand motions (Mungai & Grizzle 2021, Sections IV and VI).
//!
//! Without the `std` feature (on by default) the crate is `no_std` and holds the outputs layer:
//! [`outputs`] (virtual constraints, the set-point and literature output sets with the CoM rows,
//! tracking errors), [`bezier`] (h_d(t), re-anchoring) and [`zmp`] (eq. 12-14), all fixed-size
//! and allocation-free, and [`embedded_qp`], the controller's dense QP solved by a dual active-set
//! method in fixed-capacity storage.
//! What needs `std`, and why:
//! - `qp`: Clarabel 0.11.1 is a `std` crate (its solver keeps `std::time::Instant` timers in
//!   hash maps, its settings and errors use `String` and `serde_json`); there is no `no_std`
//!   build of it;
//! - `controller` (the SU and SP QPs, the supervisor): it solves with `qp`, nothing else of it
//!   needs `std` (fixed-size nalgebra matrices; its `Vec`s are sized once in the constructors);
//! - `motion`: the MCAP motion files (file IO, zstd, JSON, SHA-256), `motion_bounds`, the
//!   bounds a loaded motion keeps, and `limits`, the joints' limits file they take.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
// Panic-free library code (issue 8): no unwrap, expect or panic outside the tests; no indexing
// that can panic in the modules that take outside data (the motion loader, the supervisor, the
// watchdog, the QP layer, the literature fit: `deny(clippy::indexing_slicing)` at their tops).
// The numeric kernels index fixed-size matrices within their const dimensions or dimensions
// checked when the controller is built; the property tests and the fuzz target drive them with
// arbitrary sensors.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

extern crate alloc;

pub use exo_dynamics;

pub mod bezier;
pub mod contact;
pub mod embedded_qp;
pub mod outputs;
pub mod plan;
pub mod zmp;

#[cfg(feature = "std")]
pub mod motion;
// The bounds a loaded motion keeps (for its tests and its report) and the joints' limits file.
#[cfg(feature = "std")]
pub mod limits;
#[cfg(feature = "std")]
pub mod motion_bounds;

pub mod qp;

pub mod controller;

// The motion library: its index (JSON) and the blend of neighbouring cells' motions.
#[cfg(feature = "std")]
pub mod blend;
#[cfg(feature = "std")]
pub mod chair_estimate;
#[cfg(feature = "std")]
pub mod library;

#[cfg(feature = "std")]
pub use motion::{Motion, MotionError};
