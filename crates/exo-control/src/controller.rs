//! The QP input-output controllers of Section VI: for now the SU ("standing up") controller of
//! one domain, eq. 33-34 ([`SuDomain`]); the SP controller and the hybrid supervisor of Fig. 5
//! come later.
//!
//! One tick of [`SuDomain::step`]:
//! 1. the dynamics terms at (q, qdot) and the wrenches eliminated as affine functions of
//!    x = [u (12); zeta (3)] ([`ContactElimination`], DESIGN.md's corrected eq. 33);
//! 2. the virtual constraints y, ydot against the Bezier h_d(t) and the commanded output
//!    acceleration Y = d2h_d - Kd ydot - Kp y (eq. 17-19);
//! 3. the reduced QP of eq. 34 over x ([`contact_rows`]: Fz >= 0, friction, torsion, ZMP in the
//!    support polygon; torque and user-force bounds), updated in place and solved by Clarabel
//!    ([`crate::qp`]).
//!
//! Everything is allocated in [`SuDomain::new`]; a tick allocates nothing of exo's own (Clarabel's
//! `solve` makes one allocation, see [`crate::qp`]) and never panics.

pub mod contact_rows;
mod elimination;
mod error;
mod su;

pub use elimination::{ContactElimination, NC_MAX, NV, NX};
pub use error::ControlError;
pub use su::{SuCommand, SuDomain, SuSettings, TABLE8_TORQUE_MAX_NM};
