//! The colliders: a box under each sole, a ball at the sitting point, the ground (the
//! half-space z <= 0) and the seat (a fixed box whose top is at the chair height). No other
//! link has a collider, so the exo-system never touches itself.
//!
//! Friction: rapier combines the coefficients of the two colliders of a contact by the
//! stronger of their two combine rules. Every collider here uses `Min` with the coefficient of
//! the surface it is meant to touch (soles and ground `mu_feet`, sitting ball and seat
//! `mu_chair`), so a sole on the ground and the ball on the seat get exactly the coefficient
//! set; a sole on the seat would get the smaller of the two. No restitution (plastic impacts).

use exo_dynamics::{FrameId, Model, Se3};
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::dynamics::{CoefficientCombineRule, RigidBodyBuilder};
use rapier3d_f64::geometry::{ColliderBuilder, ColliderHandle, SharedShape};
use rapier3d_f64::math::Vector;
use rapier3d_f64::pipeline::PhysicsWorld;

use super::convert;
use super::multibody::{slot_of, Rig};
use super::settings::{RapierSettings, SEAT_BALL_RADIUS, SOLE_THICKNESS};
use crate::plants::error::BuildError;
use crate::plants::seat::{SEAT_DEPTH, SEAT_THICKNESS, SEAT_WIDTH};

/// The contact pairs the plant reads, in Gamma order: right sole, left sole, seat.
pub(crate) const PAIRS: usize = 3;

/// `builder` with Coulomb coefficient `mu` combined by `Min` (so that a contact with another
/// collider of the same coefficient and rule gets exactly `mu`), no restitution and no mass
/// (the bodies' inertias are the model's).
pub fn with_friction(builder: ColliderBuilder, mu: f64) -> ColliderBuilder {
    builder
        .friction(mu)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(0.0)
        .restitution_combine_rule(CoefficientCombineRule::Min)
        .density(0.0)
}

/// A frame of the model: its body slot and its placement on that body (model frame).
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyFrame {
    pub slot: usize,
    pub placement: Se3,
}

impl BodyFrame {
    /// The frame called `name`.
    pub fn new(model: &Model, name: &'static str) -> Result<Self, BuildError> {
        let id = model.frame_id(name).ok_or(BuildError::MissingFrame(name))?;
        Self::of(model, id, name)
    }

    fn of(model: &Model, id: FrameId, name: &'static str) -> Result<Self, BuildError> {
        let f = model.frame(id)?;
        let slot = slot_of(f.parent).ok_or(BuildError::FrameLayout(name))?;
        Ok(Self { slot, placement: f.placement })
    }
}

/// The colliders' handles.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Colliders {
    /// The exo-system's side of each pair: right sole, left sole, sitting ball.
    pub person: [ColliderHandle; PAIRS],
    /// The world's side: ground, ground, seat.
    pub surface: [ColliderHandle; PAIRS],
}

impl Colliders {
    /// Adds the colliders of `model`'s soles and sitting point to `rig`'s bodies, and the
    /// ground and the seat of `settings` to `world`.
    pub fn build(
        model: &Model,
        rig: &Rig,
        settings: &RapierSettings,
        world: &mut PhysicsWorld,
    ) -> Result<Self, BuildError> {
        let mut person = Vec::with_capacity(PAIRS);
        for side in ["r", "l"] {
            let (body, sole) = sole_box(model, side)?;
            let at = rig.local(body, &sole.pose);
            let c = with_friction(ColliderBuilder::new(sole.shape), settings.mu_feet).position(convert::pose(&at));
            person.push(world.colliders.insert_with_parent(c, rig.bodies[body], &mut world.bodies));
        }
        let sp = BodyFrame::new(model, "sitting_point")?;
        let centre = sp.placement.translation + Vector3::new(0.0, 0.0, SEAT_BALL_RADIUS);
        let ball = with_friction(ColliderBuilder::ball(SEAT_BALL_RADIUS), settings.mu_chair)
            .position(convert::pose(&rig.local(sp.slot, &Se3::new(Matrix3::identity(), centre))));
        person.push(world.colliders.insert_with_parent(ball, rig.bodies[sp.slot], &mut world.bodies));

        let fixed = world.insert_body(RigidBodyBuilder::fixed());
        let ground = with_friction(ColliderBuilder::new(SharedShape::halfspace(Vector::Z)), settings.mu_feet);
        let ground = world.colliders.insert_with_parent(ground, fixed, &mut world.bodies);
        let seat_centre =
            Vector3::new(settings.seat_front_x - 0.5 * SEAT_DEPTH, 0.0, settings.chair_height - 0.5 * SEAT_THICKNESS);
        let seat = ColliderBuilder::cuboid(0.5 * SEAT_DEPTH, 0.5 * SEAT_WIDTH, 0.5 * SEAT_THICKNESS)
            .position(convert::pose(&Se3::new(Matrix3::identity(), seat_centre)));
        let seat = world.colliders.insert_with_parent(with_friction(seat, settings.mu_chair), fixed, &mut world.bodies);
        Ok(Self { person: [person[0], person[1], person[2]], surface: [ground, ground, seat] })
    }
}

/// A sole's box: its shape and its pose on the foot's body.
struct SoleBox {
    shape: SharedShape,
    pose: Se3,
}

/// The box under sole `side` (`"r"` or `"l"`): its bottom face is the rectangle spanned by the
/// corner frames `*_sole_{fl,fr,rl,rr}` (in the sole frame's plane), [`SOLE_THICKNESS`] thick.
/// Returns the foot's body slot too.
fn sole_box(model: &Model, side: &'static str) -> Result<(usize, SoleBox), BuildError> {
    let (sole_name, corners): (&'static str, [&'static str; 4]) = match side {
        "r" => ("r_sole", ["r_sole_fl", "r_sole_fr", "r_sole_rl", "r_sole_rr"]),
        _ => ("l_sole", ["l_sole_fl", "l_sole_fr", "l_sole_rl", "l_sole_rr"]),
    };
    let sole = BodyFrame::new(model, sole_name)?;
    let to_sole = sole.placement.inverse();
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for name in corners {
        let c = BodyFrame::new(model, name)?;
        if c.slot != sole.slot {
            return Err(BuildError::FrameLayout(name));
        }
        let p = to_sole.act_point(&c.placement.translation);
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    let half = 0.5 * (hi - lo);
    if !(half.x > 0.0 && half.y > 0.0) || half.z.abs() > 1e-9 {
        return Err(BuildError::FrameLayout(sole_name));
    }
    let centre = Vector3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.5 * SOLE_THICKNESS);
    let pose = sole.placement.compose(&Se3::new(Matrix3::identity(), centre));
    Ok((sole.slot, SoleBox { shape: SharedShape::cuboid(half.x, half.y, 0.5 * SOLE_THICKNESS), pose }))
}
