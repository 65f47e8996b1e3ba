//! The exo-system as a rapier reduced-coordinate multibody: one rigid body per body of the
//! model's tree (the torso, the free-floating root, then the body of each of the 12 joints)
//! with the model's mass, centre of mass and inertia, joined by revolute multibody joints on
//! the model's joint axes at the model's joint placements.
//!
//! A model joint `i` places its body at `placement_i * Rot(axis_i, q)` in its parent's frame;
//! a rapier revolute joint at `frame1 * Rot_x(q) * frame2^-1`. With `A` a rotation taking x
//! to the axis, `frame1 = placement_i * A` and `frame2 = A` give the same pose for every q.
//! rapier's rigid-body frames are the model's body frames, except the root's: rapier's free
//! root moves its frame's origin with the velocity of its centre of mass (its generalised
//! velocity), which is right only if the two coincide, so the torso's rapier frame is the
//! model's torso frame moved to the torso's centre of mass (same axes). Everything placed on
//! the torso (its children's joints, its frames, its collider) is re-expressed in that frame
//! ([`Rig::local`]). rapier's default joint damping (0.1 on every angular coordinate) is
//! removed and self-contacts are off. With stops, each joint stops at the model's limits (the
//! URDF's `<limit>`: the device's hardware bounds, Table 7's +- 5 degrees) as a rapier joint
//! limit, an inelastic one-sided constraint on the joint's coordinate.

use exo_dynamics::{JointKind, Model, Se3};
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::dynamics::{
    GenericJointBuilder, JointAxesMask, JointAxis, Multibody, MultibodyIndex, MultibodyJointSet, RigidBodyBuilder,
    RigidBodyHandle, RigidBodySet,
};
use rapier3d_f64::pipeline::PhysicsWorld;

use super::convert;
use crate::plants::error::{BuildError, PlantError};

/// Number of bodies: the torso and the bodies of the 12 joints.
pub(crate) const NB: usize = 13;
/// Number of actuated joints.
pub(crate) const NJ: usize = exo_dynamics::EXO_NU;
/// The model joint whose body is the torso (the last of the six virtual base joints).
pub(crate) const ROOT_JOINT: usize = 6;

/// The handles of the multibody and of its bodies, in body slots: slot 0 the torso, slot
/// `1 + k` the body moved by joint `k` (`q[6 + k]`).
#[derive(Debug, Clone)]
pub(crate) struct Rig {
    pub multibody: MultibodyIndex,
    pub bodies: [RigidBodyHandle; NB],
    /// The multibody link id of each slot.
    pub links: [usize; NB],
    /// The body slot of each joint's parent.
    pub parent: [usize; NJ],
    /// Each joint's unit axis in its child body's frame (which the rotation keeps).
    pub axes: [Vector3<f64>; NJ],
    /// The torso's centre of mass in its (model) frame.
    pub root_com: Vector3<f64>,
    /// The origin of each body's rapier frame in its model frame (same axes): the torso's
    /// centre of mass for the root, zero for the others.
    pub offsets: [Vector3<f64>; NB],
}

/// The body slot of model joint `joint`'s body, if it is a real (non-virtual) body.
pub(crate) fn slot_of(joint: usize) -> Option<usize> {
    (ROOT_JOINT..ROOT_JOINT + NB).contains(&joint).then(|| joint - ROOT_JOINT)
}

impl Rig {
    /// Adds the exo-system of `model` (checked to be the exo's 18 coordinates) to `world`, its
    /// joints stopping at the model's limits with `stops`.
    pub fn build(model: &Model, world: &mut PhysicsWorld, stops: bool) -> Result<Self, BuildError> {
        model.check_joint_order(&exo_dynamics::EXO_JOINT_ORDER)?;
        for i in 1..=ROOT_JOINT {
            let identity = model.placement(i).is_some_and(|p| *p == Se3::IDENTITY);
            if !identity {
                return Err(BuildError::Topology { what: "a virtual base joint has a placement", joint: i });
            }
            if i < ROOT_JOINT && model.inertia(i).is_some_and(|b| b.mass != 0.0) {
                return Err(BuildError::Topology { what: "a virtual base body has mass", joint: i });
            }
        }
        let root_com = model.inertia(ROOT_JOINT).map_or(Vector3::zeros(), |b| b.com);
        let mut offsets = [Vector3::zeros(); NB];
        offsets[0] = root_com;
        let mut bodies = Vec::with_capacity(NB);
        for (slot, offset) in offsets.iter().enumerate() {
            let joint = ROOT_JOINT + slot;
            let mut inertia = *model.inertia(joint).ok_or(BuildError::Topology { what: "no inertia", joint })?;
            inertia.com -= offset;
            let mprops = convert::mass_properties(&inertia)
                .ok_or(BuildError::Topology { what: "a body's mass or principal inertia is not positive", joint })?;
            let body = RigidBodyBuilder::dynamic().additional_mass_properties(mprops).can_sleep(false);
            bodies.push(world.insert_body(body));
        }
        let mut parent = [0; NJ];
        let mut axes = [Vector3::zeros(); NJ];
        for k in 0..NJ {
            let joint = ROOT_JOINT + 1 + k;
            let j = model.joint(joint).ok_or(BuildError::Topology { what: "no joint", joint })?;
            if j.kind() != JointKind::Revolute {
                return Err(BuildError::Topology { what: "an actuated joint is not revolute", joint });
            }
            let p = model.parent(joint).and_then(slot_of).filter(|&p| p < 1 + k);
            parent[k] = p.ok_or(BuildError::Topology { what: "a joint's parent is not an earlier body", joint })?;
            axes[k] = *j.axis();
            let a = convert::x_along(j.axis());
            let placement = model.placement(joint).ok_or(BuildError::Topology { what: "no placement", joint })?;
            let frame1 = shift(&offsets[parent[k]], &placement.compose(&Se3::new(a, Vector3::zeros())));
            let frame2 = Se3::new(a, Vector3::zeros());
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(convert::pose(&frame1))
                .local_frame2(convert::pose(&frame2))
                .contacts_enabled(false);
            if stops {
                let l = model.limits(6 + k).ok_or(BuildError::Topology { what: "no joint limits", joint })?;
                builder = builder.limits(JointAxis::AngX, [l.lower, l.upper]);
            }
            let data = builder.build();
            world
                .multibody_joints
                .insert(bodies[parent[k]], bodies[1 + k], data, true)
                .ok_or(BuildError::Joint { joint })?;
        }
        let mut handles = [bodies[0]; NB];
        handles.copy_from_slice(&bodies);
        let root = *world
            .multibody_joints
            .rigid_body_link(handles[0])
            .ok_or(BuildError::Topology { what: "the torso is not in a multibody", joint: ROOT_JOINT })?;
        let mut links = [0; NB];
        for (slot, h) in handles.iter().enumerate() {
            let link = world.multibody_joints.rigid_body_link(*h);
            links[slot] = link
                .filter(|l| l.multibody == root.multibody)
                .ok_or(BuildError::Topology {
                    what: "a body is not in the torso's multibody",
                    joint: ROOT_JOINT + slot,
                })?
                .id;
        }
        let rig = Rig { multibody: root.multibody, bodies: handles, links, parent, axes, root_com, offsets };
        let mb = rig.multibody_in(&mut world.multibody_joints)?;
        mb.set_self_contacts_enabled(false);
        mb.forward_kinematics(&world.bodies, true);
        mb.damping_mut().fill(0.0);
        if mb.ndofs() != 6 + NJ {
            return Err(BuildError::Topology { what: "the multibody does not have 18 degrees of freedom", joint: 0 });
        }
        Ok(rig)
    }

    /// `x`, a pose in body `slot`'s model frame, in its rapier frame.
    pub fn local(&self, slot: usize, x: &Se3) -> Se3 {
        shift(&self.offsets[slot], x)
    }

    /// The world pose of body `slot`'s model frame.
    pub fn body_pose(&self, bodies: &RigidBodySet, slot: usize) -> Se3 {
        let o = self.offsets[slot];
        convert::se3(bodies[self.bodies[slot]].position()).compose(&Se3::new(Matrix3::identity(), -o))
    }

    /// The rapier pose of body `slot` whose model frame is at `x` (world).
    pub fn rapier_pose(&self, slot: usize, x: &Se3) -> Se3 {
        x.compose(&Se3::new(Matrix3::identity(), self.offsets[slot]))
    }

    /// The multibody.
    pub fn multibody<'w>(&self, set: &'w MultibodyJointSet) -> Result<&'w Multibody, PlantError> {
        set.get_multibody(self.multibody).ok_or(MISSING)
    }

    /// The multibody, mutably (from the joint set alone, so that the body set can be
    /// borrowed beside it).
    pub fn multibody_in<'w>(&self, set: &'w mut MultibodyJointSet) -> Result<&'w mut Multibody, PlantError> {
        set.get_multibody_mut(self.multibody).ok_or(MISSING)
    }
}

/// `x` re-expressed in a frame whose origin is at `offset` (same axes).
fn shift(offset: &Vector3<f64>, x: &Se3) -> Se3 {
    Se3::new(x.rotation, x.translation - offset)
}

const MISSING: PlantError = PlantError::Engine("the multibody is gone");
