//! A quadratic program of fixed sparsity: set up once, updated in place every tick, solved
//! without allocating in exo's own code, on either backend ([`QpBackend`], [`QpSolver`]): Clarabel
//! (std builds, the reference) or the embedded dense solver ([`crate::embedded_qp`], no_std).
//!
//! The controller's QP (eq. 34 for SU, eq. 44 for SP) is
//!
//! ```text
//! minimise   1/2 x' P x + q' x
//! subject to A_eq x  = b_eq
//!            A_in x <= b_in
//! ```
//!
//! over x = [u (12); zeta (3)]. Which entries of P, A_eq and A_in can be nonzero is fixed per
//! domain; their values change every tick. So the split is:
//!
//! - [`QpPattern`]: the dimensions and the sparsity patterns (lists of `(row, col)`; P by its
//!   upper triangle). The order of each list is the order of the values given later.
//! - [`QpData`], [`QpSolution`], [`QpStatus`], [`QpError`], [`QpSettings`], [`QpBackend`] and
//!   [`QpSolver`]: no_std, the same on every build. The rest of this list is Clarabel's backend.
//! - [`Qp::new`]: builds Clarabel's CSC matrices and its `DefaultSolver` once, from the pattern
//!   and a first, representative [`QpData`] (Clarabel's Ruiz equilibration is computed from it
//!   and kept for every later update). All allocation happens here.
//! - [`Qp::update`] (or [`Qp::set_p`], [`Qp::set_q`], [`Qp::set_a_eq`], ...): new values in the
//!   pattern's order, checked (lengths, finiteness) before anything is written, then scattered
//!   into preallocated CSC buffers and handed to Clarabel's in-place `update_P/q/A/b`.
//! - [`Qp::solve`]: runs the interior-point method and maps Clarabel's status to [`QpStatus`];
//!   a usable result is a [`QpSolution`] borrowing the solver's vectors, anything else a
//!   [`QpError::NotSolved`].
//!
//! # Allocation
//! `update`, the `set_*` calls and every error path allocate nothing. `solve` allocates nothing
//! of exo's own; Clarabel 0.11.1's `solve()` itself makes one heap allocation per call (after
//! the first, which makes two): its internal timers. `Info::reset` resets the "solve" timer,
//! which clears that timer's map of sub-timers; the "IP iteration" sub-timer and its own
//! (`HashMap`) map are dropped with it, and the first nested timer of the next iteration loop
//! re-creates that map's table (404 bytes here), freed again at the next solve. Timing is not
//! optional in 0.11.1 (no feature flag; `timers` is a public field but `solve` unwraps it and
//! `Timers` has no constructor other than `Default`), and no setting changes the count
//! (`tests/qp_realtime.rs` tries refinement, equilibration, a time limit, the solve method,
//! presolve and max_iter, and pins the count at one). A true zero is not reachable cleanly: it
//! needs a patched Clarabel (resetting sub-timers in place instead of clearing their map is a
//! few lines) or a real-time allocator that serves this fixed-size block in bounded time.
//!
//! # Performance
//! On the controller's size (15 variables, 3 + 50 rows, 225 stored A values) the default
//! settings solve in ~84 us median / ~160 us p99 on this project's machine; storing A dense, or
//! Clarabel's own defaults, cost 1.7-4x that. Figures and each step: benches/README.md.
//!
//! # no_std
//! Clarabel needs `std` (no `#![no_std]`; `std::collections::HashMap` and `std::time::Instant`
//! in its timers, `std::io::Write` for its printing on the solve path, `std::fs::File` in its
//! print targets, thiserror 1 and lazy_static), so its backend ([`Qp`], [`QpInfo`], the CSC
//! layout) is behind the `std` feature; the rest of the module is the no_std core's.
//!
//! # Examples
//! ```
//! # #[cfg(feature = "std")] {
//! use exo_control::qp::{Qp, QpData, QpPattern, QpSettings};
//! // min 1/2 (x0^2 + x1^2) - x0 - x1  s.t.  x0 + x1 = 1,  x0 <= 0.2
//! let pattern = QpPattern::new(2, 1, 1)
//!     .with_p_diagonal()
//!     .with_a_eq([(0, 0), (0, 1)])
//!     .with_a_in([(0, 0)]);
//! let data = QpData { p: &[1.0, 1.0], q: &[-1.0, -1.0], a_eq: &[1.0, 1.0], b_eq: &[1.0], a_in: &[1.0], b_in: &[0.2] };
//! let mut qp = Qp::new(&pattern, &data, &QpSettings::default())?;
//! let x = qp.solve()?.x;
//! assert!((x[0] - 0.2).abs() < 1e-6 && (x[1] - 0.8).abs() < 1e-6);
//! # }
//! # Ok::<(), exo_control::qp::QpError>(())
//! ```

mod backend;
#[cfg(feature = "std")]
mod clarabel;
#[cfg(feature = "std")]
mod csc;
mod data;
mod error;
mod pattern;
mod settings;
mod status;

pub(crate) use backend::WarmStart;
pub use backend::{QpBackend, QpSolver};
#[cfg(feature = "std")]
pub use clarabel::{Qp, QpInfo};
pub use data::{QpData, QpSolution};
pub use error::{PatternDefect, QpError};
pub use pattern::QpPattern;
pub use settings::QpSettings;
pub use status::QpStatus;
