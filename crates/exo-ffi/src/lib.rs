//! exo-ffi: the C ABI of the sit-to-stand controller, for firmware and other C callers. Its
//! header, `include/exo.h`, is generated from these sources by cbindgen (cbindgen.toml) and
//! checked current by tests/header.rs; the header's comments are these doc comments.
//!
//! The controller lives in a buffer the caller provides ([`exo_controller_size`],
//! [`exo_controller_align`]); [`exo_init`] builds it there from a firmware image (the model
//! and the motion, `exo_control::image`), [`exo_step`] runs one tick from the raw sensor frame
//! ([`ExoRawFrame`]: the base estimate, then the hybrid controller) to the command
//! ([`ExoCommand`]) with a deadline check, [`exo_drop`] frees it. Every failure is a stable
//! code ([`status`]).
//!
//! Files: [`status`] (the codes), [`frame`] (the sensor frame), [`command`] (the command),
//! `controller` (the state in the buffer, its tick, deadline and safe command), `api` (the
//! entry points and their pointer checks), `build_id` (which compilation is linked),
//! `platform` (the firmware runtime, without std).
//!
//! # Builds
//! - With `std` (the default; the host's staticlib and rlib): the system allocator, and a
//!   panic (none is expected) caught in every entry point (`EXO_ERR_PANIC`). The controller
//!   runs the embedded QP solver even where exo-control is built with std (and Clarabel).
//! - Without `std` (`--no-default-features`, e.g. for thumbv7em-none-eabihf): `no_std` +
//!   `alloc`, a static library for a C firmware, which defines the allocator and the panic
//!   hook the header declares (`exo_platform_alloc`, `exo_platform_free`,
//!   `exo_platform_panic`). This build is for linking, not for `cargo test` (the tests need
//!   std, whose panic handler would be a second one). A Rust firmware uses exo-control
//!   directly instead.
//!
//! # Memory
//! - The caller's buffer holds the top-level structure only: `exo_controller_size()` bytes
//!   (8 560 on x86-64), at most [`EXO_CONTROLLER_SIZE_MAX`] on every build (a compile-time
//!   check).
//! - `exo_init` allocates the controller's workspaces through the global allocator: for the
//!   chair-to-stand motion 544 allocations, 744 522 bytes in all, 246 568 kept
//!   (tests/allocations.rs, x86-64); `exo_drop` frees all of them. `exo_step` allocates nothing
//!   on any path, refusals included (the same test counts).
//! - Stack: the controller's construction took 46 kB and a tick 35 kB on the Cortex-M7 of
//!   `scripts/pil` (docs/firmware.md); `exo_init` adds its own frames to the first.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]
#![deny(unsafe_op_in_unsafe_fn)]

mod api;
mod build_id;
pub mod command;
mod controller;
pub mod frame;
#[cfg(not(feature = "std"))]
mod platform;
pub mod status;

pub use api::{
    exo_controller_align, exo_controller_size, exo_drop, exo_init, exo_step, ExoController, EXO_CONTROLLER_ALIGN_MAX,
    EXO_CONTROLLER_SIZE_MAX,
};
pub use build_id::exo_build_id;
pub use command::ExoCommand;
pub use controller::controller_settings;
pub use frame::ExoRawFrame;
pub use status::{exo_status_name, ExoStatus};
