//! One domain of a motion: its knots, virtual constraints and Bezier fit.

use std::collections::BTreeMap;

use super::format::{NQ, NU};
use crate::contact::Contact;
use crate::outputs::QuadraticTerm;
use crate::plan::{Guard, ZmpPolygon};

/// One collocation knot (a `/motion/<domain>/knot` message).
#[derive(Debug, Clone, PartialEq)]
pub struct Knot {
    /// Index in its domain.
    pub index: usize,
    /// Time from the start of the motion, s.
    pub t: f64,
    /// Generalised coordinates (m, rad).
    pub q: [f64; NQ],
    /// Their rates.
    pub qdot: [f64; NQ],
    /// Their accelerations.
    pub qddot: [f64; NQ],
    /// Joint torques, N m, ordered as `q_names[6..]`.
    pub u: [f64; NU],
    /// User force at the torso top, world axes, N.
    pub zeta_world: [f64; 3],
    /// The same force in torso axes, N.
    pub zeta_torso: [f64; 3],
    /// Contact wrenches in the domain's contact order, world axes (N, N m).
    pub wrench: Vec<f64>,
    /// ZMP on the ground, world x, y, m.
    pub zmp: [f64; 2],
    /// Centre of mass, world, m.
    pub com: [f64; 3],
}

/// Virtual constraints `h0(q) = H0 q + quadratic terms` (eq. 29) of a domain.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualConstraints {
    /// Output names (ny).
    pub outputs: Vec<String>,
    /// H0, ny rows of 18.
    pub h0: Vec<[f64; NQ]>,
    /// Quadratic terms.
    pub quadratic: Vec<QuadraticTerm>,
    /// Free-form design metrics.
    pub metrics: BTreeMap<String, f64>,
}

/// The Bezier fit of h_d(t) of a domain (eq. 45): with `s = (t - t_start) / duration`,
/// `h_d = sum_k coefficients[.][k] C(M, k) s^k (1 - s)^(M - k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Bezier {
    /// Output names, those of the virtual constraints.
    pub outputs: Vec<String>,
    /// Degree M.
    pub degree: usize,
    /// ny rows of M + 1 coefficients.
    pub coefficients: Vec<Vec<f64>>,
    /// Start of the domain, s.
    pub t_start: f64,
    /// Duration of the domain, s.
    pub duration: f64,
    /// Per output, max over the knots of |h0(q_k) - h_d(t_k)|.
    pub fit_error: Vec<f64>,
}

/// One domain of the hybrid motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// Name, e.g. `sitting`.
    pub name: String,
    /// Position in the motion.
    pub index: usize,
    /// Start time, s.
    pub t_start: f64,
    /// Duration, s.
    pub duration: f64,
    /// Contacts, in Gamma order.
    pub contacts: Vec<Contact>,
    /// How the domain ends.
    pub guard: Guard,
    /// The support polygon the domain keeps its ZMP in.
    pub zmp_polygon: ZmpPolygon,
    /// Degree of the Bezier fit.
    pub bezier_degree: usize,
    /// Knots, increasing in time, the first at `t_start`, the last at `t_start + duration`.
    pub knots: Vec<Knot>,
    /// Virtual constraints.
    pub virtual_constraints: VirtualConstraints,
    /// Bezier fit.
    pub bezier: Bezier,
}

impl Domain {
    /// Number of contact wrench components (sum of the contacts' dimensions).
    pub fn wrench_len(&self) -> usize {
        self.contacts.iter().map(|c| c.dim()).sum()
    }
}
