//! [`PlanKnot`]: one collocation knot as the controller reads it: where it starts a domain's QP
//! (t, q, qdot) and the optimal feedforward it tracks there (u*, zeta*; Section VI-A).

use exo_dynamics::{EXO_NQ, EXO_NU};

/// One knot of a domain's plan. `repr(C)`, 52 `f64` and no padding: the firmware image's
/// knots are these bytes, read in place ([`super::image`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct PlanKnot {
    /// Time from the start of the motion, s.
    pub t: f64,
    /// Generalised coordinates (m, rad; DESIGN.md order).
    pub q: [f64; EXO_NQ],
    /// Their rates.
    pub qdot: [f64; EXO_NQ],
    /// The optimal joint torques u*, N m (joint order).
    pub u: [f64; EXO_NU],
    /// The optimal user force zeta*, torso axes, N.
    pub zeta_torso: [f64; 3],
}
