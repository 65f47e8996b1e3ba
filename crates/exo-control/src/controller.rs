//! The QP input-output controllers of Section VI and the hybrid supervisor of Fig. 5.
//!
//! - [`DomainController`]: one domain's QP, SU (eq. 33-34, tracking the Bezier with the optimal
//!   feedforward) or SP (eq. 44, holding the set point of eq. 35), with the fallbacks.
//! - [`Controller`]: the product API. The supervisor runs the domains of a motion in the order
//!   of Fig. 5 (sitting, stand 1, stand 2, stopping), switching on the sensors, re-anchoring
//!   each domain's Bezier at its start, and aborts safely when it cannot go on ([`abort`]).
//!
//! One tick of an SU domain:
//! 1. the dynamics terms at (q, qdot) and the wrenches eliminated as affine functions of
//!    x = [u (12); zeta (3)] ([`ContactElimination`], DESIGN.md's corrected eq. 33);
//! 2. the virtual constraints y, ydot against the Bezier h_d(t) and the commanded output
//!    acceleration Y = d2h_d - Kd ydot - Kp y (eq. 17-19);
//! 3. the reduced QP over x ([`contact_rows`]: Fz >= 0, friction, torsion, each foot's CoP in
//!    its sole, ZMP in the support polygon; torque and user-force bounds), updated in place and
//!    solved on the QP backend ([`crate::qp`]: Clarabel with std, the embedded solver).
//!
//! no_std: it is built from a [`crate::plan::Plan`]; only the literature objectives' fit
//! (`fit_outputs`) needs std. Everything is allocated in the constructors (lib.rs, "Allocation",
//! gives the bytes); a tick allocates nothing of exo's own
//! (Clarabel's `solve` makes one allocation, see [`crate::qp`]; on the embedded backend a tick
//! allocates nothing at all, fallbacks included: exo-sim's tests/embedded_tick_allocations.rs)
//! and never panics.

pub mod abort;
mod cholesky;
pub mod contact_rows;
pub mod disturbance;
mod domain;
mod elimination;
mod error;
mod exact_sum;
#[cfg(feature = "std")]
mod literature_fit;
mod objectives;
mod reduction;
mod sole;
mod supervisor;
pub mod watchdog;

pub use abort::{Abort, AbortMode, AbortReason, AbortSettings};
pub use domain::{
    support_polygon, DomainCommand, DomainController, DomainSettings, Fallback, Law, SpSettings, TABLE8_TORQUE_MAX_NM,
};
pub use elimination::{ContactElimination, NC_MAX, NQP, NV};
pub use error::ControlError;
#[cfg(feature = "std")]
pub use literature_fit::fit_outputs;
pub use objectives::Objectives;
pub use sole::{SoleCorners, SoleRectangle};
pub use supervisor::{
    Command, Controller, ControllerSettings, Phase, Sensors, SENSOR_JOINT_MARGIN_RAD, SENSOR_MAX_FORCE_N,
    SENSOR_MAX_RATE,
};
pub use watchdog::WatchdogSettings;
