//! The controlled outputs of the QP I/O controllers: what the controller regulates, its
//! Jacobian and its `Jdot qdot` (eq. 17-20), and the tracking errors that feed the QP (eq. 18).
//!
//! - [`VirtualConstraints`]: the motion's virtual constraints, h0(q) = H0 q + sum coef q_i q_j
//!   (eq. 29), as designed by the pipeline and stored in the motion file.
//! - The fixed output sets of the set-point controller (eq. 35) and of the literature baselines
//!   (eq. 36): centre-of-mass components from exo-dynamics and linear selections of q.
//! - [`OutputSet`]: any of them, so that the QP code takes one type. Its
//!   [`OutputSet::evaluate`] fills an [`OutputTerms`]: h (ny), J_h (ny x 18), Jdot_h qdot (ny)
//!   and J_h qdot (ny).
//! - [`DesiredOutputs`]: h_d, dh_d/dt and d2h_d/dt2 (from a [`crate::bezier::BezierOutputs`],
//!   or a constant set point), and [`TrackingError`]: y = h0 - h_d, ydot = J_h qdot - dh_d/dt and
//!   the commanded output acceleration Y = d2h_d/dt2 - Kd ydot - Kp y with [`TrackingGains`].
//!
//! Everything here is fixed-capacity ([`MAX_OUTPUTS`] outputs, nalgebra's stack matrices) but
//! the virtual constraints' quadratic terms, allocated (as many as kept, at most
//! [`MAX_QUADRATIC_TERMS`]) when they are made: no allocation after, no panic on any input,
//! `no_std`.
//! A loaded motion makes them with `Motion::plan` (`crate::motion`, behind the `std` feature).
//!
//! # Examples
//! ```
//! use exo_control::outputs::{DesiredOutputs, OutputTerms, QuadraticTerm, TrackingError,
//!                            TrackingGains, VirtualConstraints, NQ};
//! // One output: torso pitch (q[4]) plus 0.5 q[4]^2.
//! let mut row = [0.0; NQ];
//! row[4] = 1.0;
//! let vc = VirtualConstraints::new(&[row], &[QuadraticTerm { row: 0, i: 4, j: 4, coef: 0.5 }])?;
//! let (mut q, mut qdot) = ([0.0; NQ], [0.0; NQ]);
//! q[4] = 0.2;
//! qdot[4] = 1.0;
//! let mut terms = OutputTerms::new();
//! vc.evaluate(&q, &qdot, &mut terms)?;
//! assert!((terms.h()[0] - 0.22).abs() < 1e-15); // 0.2 + 0.5 * 0.04
//! assert!((terms.jacobian()[(0, 4)] - 1.2).abs() < 1e-15); // 1 + 2 * 0.5 * 0.2
//! assert!((terms.jdot_qdot()[0] - 1.0).abs() < 1e-15); // 2 * 0.5 * 1^2
//!
//! let desired = DesiredOutputs::constant(&[0.2])?;
//! let mut err = TrackingError::new();
//! err.update(&terms, &desired, &TrackingGains::default())?;
//! assert!((err.y()[0] - 0.02).abs() < 1e-15);
//! # Ok::<(), exo_control::outputs::OutputError>(())
//! ```

mod error;
mod sets;
mod terms;
mod tracking;
mod virtual_constraints;

pub use error::OutputError;
pub use sets::OutputSet;
pub use terms::{DesiredOutputs, OutputTerms};
pub use tracking::{TrackingError, TrackingGains, DEFAULT_NATURAL_FREQUENCY};
pub use virtual_constraints::{QuadraticTerm, VirtualConstraints, MAX_QUADRATIC_TERMS};

use exo_dynamics::EXO_JOINT_ORDER;

/// Number of generalised coordinates q (and of velocities qdot): the columns of J_h.
pub const NQ: usize = exo_dynamics::EXO_NQ;

/// The most outputs an output set can have (the standing domain's 18 - 12 = 6).
pub const MAX_OUTPUTS: usize = 6;

/// The `q` index of a coordinate of [`EXO_JOINT_ORDER`], by name (evaluated at compile time;
/// a name that is not there fails the build).
#[allow(clippy::panic)] // only ever evaluated in const items: a bad name is a compile error
pub(crate) const fn coordinate(name: &str) -> usize {
    let mut k = 0;
    while k < EXO_JOINT_ORDER.len() {
        if str_eq(EXO_JOINT_ORDER[k], name) {
            return k;
        }
        k += 1;
    }
    panic!("not a coordinate of EXO_JOINT_ORDER");
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut k = 0;
    while k < a.len() {
        if a[k] != b[k] {
            return false;
        }
        k += 1;
    }
    true
}

/// Checks a state vector: `NQ` long and finite.
pub(crate) fn check_state(arg: &'static str, x: &[f64]) -> Result<(), OutputError> {
    if x.len() != NQ {
        return Err(OutputError::SizeMismatch { arg, expected: NQ, got: x.len() });
    }
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(OutputError::NonFinite { arg, index }),
    }
}
