//! A loaded motion as the real-time core's data: its [`Plan`], with the virtual constraints
//! (eq. 29) and Bezier fits (eq. 45) in the fixed-capacity types of [`crate::outputs`] and
//! [`crate::bezier`]. The loader knows those no_std types; they do not know the loader.

use std::borrow::Cow;

use super::domain::{Bezier, Domain, Knot, VirtualConstraints};
use super::loader::Motion;
use crate::bezier::BezierOutputs;
use crate::outputs::{self, OutputError};
use crate::plan::{DomainPlan, Plan, PlanKnot};

impl Motion {
    /// The plan the controller is built from (the meta's user mass, friction and support
    /// polygons; each domain's contacts, guard, polygon, knots, outputs and Bezier fit).
    pub fn plan(&self) -> Result<Plan<'static>, OutputError> {
        Ok(Plan {
            domains: self.domains.iter().map(Domain::plan).collect::<Result<_, _>>()?,
            user_mass_kg: self.meta.user.mass_kg,
            friction: self.meta.friction,
            support_polygons: self.meta.support_polygons.clone(),
        })
    }
}

impl Domain {
    /// This domain's part of [`Motion::plan`].
    pub fn plan(&self) -> Result<DomainPlan<'static>, OutputError> {
        Ok(DomainPlan {
            contacts: self.contacts.clone(),
            guard: self.guard,
            zmp_polygon: self.zmp_polygon,
            knots: Cow::Owned(self.knots.iter().map(Knot::plan).collect()),
            virtual_constraints: self.virtual_constraints.to_outputs()?,
            bezier: self.bezier.to_outputs()?,
        })
    }
}

impl Knot {
    /// This knot as the controller reads it.
    pub fn plan(&self) -> PlanKnot {
        PlanKnot { t: self.t, q: self.q, qdot: self.qdot, u: self.u, zeta_torso: self.zeta_torso }
    }
}

impl VirtualConstraints {
    /// These virtual constraints (`/motion/<domain>/virtual_constraints`) as the controller's
    /// outputs.
    pub fn to_outputs(&self) -> Result<outputs::VirtualConstraints, OutputError> {
        outputs::VirtualConstraints::new(&self.h0, &self.quadratic)
    }
}

impl Bezier {
    /// This Bezier fit (`/motion/<domain>/bezier`) as the controller's desired outputs.
    pub fn to_outputs(&self) -> Result<BezierOutputs, OutputError> {
        BezierOutputs::new(&self.coefficients, self.t_start, self.duration)
    }
}
