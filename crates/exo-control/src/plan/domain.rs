//! [`DomainPlan`]: what the controller of one domain is built from: its contacts, how it ends,
//! the polygon its ZMP stays in, its knots, its virtual constraints (eq. 29) and their Bezier
//! fit h_d(t) (eq. 45).

use alloc::borrow::Cow;
use alloc::vec::Vec;

use super::guard::Guard;
use super::knot::PlanKnot;
use super::polygon::ZmpPolygon;
use crate::bezier::BezierOutputs;
use crate::contact::Contact;
use crate::outputs::VirtualConstraints;

/// One domain of a [`super::Plan`]; `'a` is the firmware image its knots are read from in place.
#[derive(Debug, Clone, PartialEq)]
pub struct DomainPlan<'a> {
    /// Contacts, in Gamma order.
    pub contacts: Vec<Contact>,
    /// How the domain ends.
    pub guard: Guard,
    /// The (shrunk) support polygon the optimisation kept the ZMP in.
    pub zmp_polygon: ZmpPolygon,
    /// Knots, increasing in time: the loader's own, or borrowed from a firmware image.
    pub knots: Cow<'a, [PlanKnot]>,
    /// The virtual constraints h0(q).
    pub virtual_constraints: VirtualConstraints,
    /// Their desired evolution h_d(t) over the domain.
    pub bezier: BezierOutputs,
}
