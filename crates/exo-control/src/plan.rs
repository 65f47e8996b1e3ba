//! [`Plan`]: the nominal motion as the real-time controller is built from it, no_std. The host's
//! MCAP loader fills it (`Motion::plan`, std); firmware gets it from its motion image, the knots
//! (most of its bytes) borrowed in place. Its vectors are sized once when it is filled; the
//! controller only reads it, at construction.
//!
//! The parts: the domains ([`domain`]) with their knots ([`knot`]) and guards ([`guard`]), the
//! support polygons ([`polygon`]) and the friction coefficients ([`friction`]).

pub mod domain;
pub mod friction;
pub mod guard;
pub mod image;
pub mod knot;
pub mod polygon;

pub use domain::DomainPlan;
pub use friction::Friction;
pub use guard::Guard;
pub use knot::PlanKnot;
pub use polygon::{SupportPolygon, SupportPolygons, ZmpPolygon};

use alloc::vec::Vec;

/// A motion's plan: its domains in order and what the QPs of every domain share. `'a`: the
/// firmware image its knots are borrowed from (`'static` for the host loader's plan).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan<'a> {
    /// The domains, in order; the last ends with [`Guard::End`].
    pub domains: Vec<DomainPlan<'a>>,
    /// The user's mass, kg: the user-force bounds (Table 10).
    pub user_mass_kg: f64,
    /// The contacts' friction coefficients.
    pub friction: Friction,
    /// The support polygons.
    pub support_polygons: SupportPolygons,
}
