//! exo-control: the real-time QP input-output controllers (SU, SP) and the hybrid
//! supervisor of the sit-to-stand motions (Mungai & Grizzle 2021, Sections IV and VI).
//!
//! Without the `std` feature (on by default) the crate is `no_std` + `alloc` and holds the whole
//! real-time controller, construction included, as firmware links it:
//! - [`controller`]: the SU and SP domain controllers with their fallbacks, the supervisor of
//!   Fig. 5 (`Controller::new`, `Controller::step`), the watchdog, the disturbance observer, the
//!   contact elimination, the contact rows and the reduction of the equality rows;
//! - what it is built from: [`plan`] (the domains, knots, guards, support polygons and friction
//!   of a motion) and [`contact`];
//! - the outputs layer: [`outputs`] (virtual constraints, the set-point and literature output
//!   sets with the CoM rows, tracking errors), [`bezier`] (h_d(t), re-anchoring) and [`zmp`]
//!   (eq. 12-14);
//! - [`qp`] (pattern, data, status, errors, settings, the backend choice) on its one no_std
//!   backend, [`embedded_qp`]: the dense QP solved by a dual active-set method in fixed-capacity
//!   storage;
//! - [`sensing`]: the raw sensor frame and the base-state estimate that makes it the
//!   controller's input (encoders, IMU and the anchored feet);
//! - [`image`]: the firmware image's checksummed section table, read in place from flash.
//!
//! What needs `std`, and why:
//! - the Clarabel backend of [`qp`] (`qp::Qp`): Clarabel 0.11.1 is a `std` crate (its solver
//!   keeps `std::time::Instant` timers in hash maps, its settings and errors use `String` and
//!   `serde_json`); there is no `no_std` build of it. With std, [`qp::QpBackend`] chooses
//!   between it (the default, the reference) and the embedded solver;
//! - `controller::fit_outputs`, the literature baselines' Bezier fit (least squares on heap
//!   matrices, `f64::powi`; its module docs): without std the literature objectives are a
//!   setting error;
//! - `motion`: the MCAP motion files (file IO, zstd, JSON, SHA-256), which fill a [`plan::Plan`]
//!   (`Motion::plan`); `motion_bounds`, the bounds a loaded motion keeps, and `limits`, the
//!   joints' limits file they take; the motion library (`library`, `blend`, `chair_estimate`).
//!
//! # Allocation
//! The core allocates through `alloc` while it is built and never after: a tick allocates
//! nothing, its fallbacks included (exo-sim's tests/embedded_tick_allocations.rs on whole
//! closed loops; tests/init_arena.rs). What a firmware's one-time init arena must hold:
//! - the [`plan::Plan`] decoded from the image: per domain its contacts, its virtual constraints
//!   (their quadratic terms allocated, as many as there are) and Bezier fit, and the five
//!   support polygons' vertices; its knots (t, q, qdot, u*, zeta*: most of its bytes) are
//!   borrowed from the image in place ([`plan::image`]);
//! - what `Controller::new` allocates on it: one domain controller for the stages of Fig. 5 (3
//!   for each nominal motion, and SP), since one stage runs a tick. It holds what a tick writes
//!   once: the one clone of the `exo_dynamics::Model` (12 kB), the contact elimination with the
//!   one `exo_dynamics::Data` workspace (20.5 kB; the outputs' terms share it), the wrench rows,
//!   the QP's value buffers sized to the largest stage, and on the embedded backend one boxed
//!   fixed-capacity solver (32.8 kB; the rows of A written into it straight from the pattern's
//!   values), retargeted between the law's QP and the soft-equality one and between the stages
//!   (each QP's warm start kept). Each stage, one allocation a stage, keeps what is its own: its
//!   law, reference (outputs, Bezier, the knots' feedforward), the spec of its wrench rows and
//!   the reduction of its equality rows (compact indices); a switch re-targets the shared parts
//!   to it without allocating. On Clarabel each stage keeps its own two solvers (a Clarabel
//!   solver is built for its pattern).
//!
//! The large values (the solver, the workspace and its elimination, the stages, the
//! `Controller` itself with [`controller::Controller::new_boxed`]) are built in place on the
//! heap or boxed before the set-up's assembly runs below them, so construction's stack stays
//! near a tick's (on the Cortex-M7: 46 kB, a tick 35 kB; docs/firmware.md).
//!
//! Measured on the embedded backend (tests/init_arena.rs, this toolchain, to 2 %): the plan
//! decoded from an image holds 4 421 bytes for chair-to-stand and 6 471 for
//! chair-to-crouch-to-stand; `Controller::new` then allocates 682 921 and 682 937 bytes in all
//! (what a bump arena that never frees needs), at most 242 836 and 242 852 live at once, and
//! keeps 206 740 for both (the `Controller` itself is 7 680 bytes besides): with the plan,
//! 211 161 and 213 211 bytes kept, under the 256 KiB (262 144) of DESIGN.md's RAM budget.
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
pub mod image;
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
pub mod sensing;
mod sqrt;

// The motion library: its index (JSON) and the blend of neighbouring cells' motions.
#[cfg(feature = "std")]
pub mod blend;
#[cfg(feature = "std")]
pub mod chair_estimate;
#[cfg(feature = "std")]
pub mod library;

#[cfg(feature = "std")]
pub use motion::{Motion, MotionError};
