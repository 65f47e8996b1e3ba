//! [`DomainPlan`]: what the controller of one domain is built from: its contacts, how it ends,
//! the polygon its ZMP stays in, its knots, its virtual constraints (eq. 29) and their Bezier
//! fit h_d(t) (eq. 45).

use alloc::vec::Vec;

use super::guard::Guard;
use super::knot::PlanKnot;
use super::polygon::ZmpPolygon;
use crate::bezier::BezierOutputs;
use crate::contact::Contact;
use crate::outputs::VirtualConstraints;

/// One domain of a [`super::Plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct DomainPlan {
    /// Contacts, in Gamma order.
    pub contacts: Vec<Contact>,
    /// How the domain ends.
    pub guard: Guard,
    /// The (shrunk) support polygon the optimisation kept the ZMP in.
    pub zmp_polygon: ZmpPolygon,
    /// Knots, increasing in time.
    pub knots: Vec<PlanKnot>,
    /// The virtual constraints h0(q).
    pub virtual_constraints: VirtualConstraints,
    /// Their desired evolution h_d(t) over the domain.
    pub bezier: BezierOutputs,
}
