//! A second plant on rapier3d (f64): the exo-system as a reduced-coordinate multibody whose
//! feet and seat contacts are unilateral, Coulomb-frictional and can really slip, tip and lift
//! off, where the ideal [`crate::plants::ideal::IdealPlant`] holds them as bilateral constraints.
//!
//! - Model: the same [`Model`] (URDF) as the ideal plant, one rigid body per body of its tree,
//!   revolute joints on its axes at its placements, its masses, centres of mass and inertias
//!   (the `multibody` module). The multibody's mass matrix agrees with exo-dynamics' CRBA to
//!   round-off (tests/rapier_mass_matrix.rs).
//! - Contacts (the `colliders` module): a box under each sole (the corner frames' rectangle,
//!   [`SOLE_THICKNESS`] thick), a ball of radius [`SEAT_BALL_RADIUS`] resting on the seat at
//!   the `sitting_point`, the ground half-space z <= 0 and the seat, a fixed box whose top is
//!   at `chair_height`. Nothing else collides (no self-collision). Each contact has exactly
//!   the Coulomb coefficient set (`mu_feet`, `mu_chair`).
//! - Coordinates: the plant speaks ours throughout (DESIGN.md): `q = [x, y, z, yaw, pitch,
//!   roll, 12 joints]` (x, y, z the torso frame's origin), `v = qdot`; the `convert` module
//!   holds every conversion to and from rapier's.
//! - Inputs (a [`crate::plants::Inputs`], held over the tick): the joint torques `u`
//!   (+ `joint_torque`) act as equal and opposite torques about each joint's world axis on its
//!   two bodies; the user force `zeta` (torso_top frame axes, as the ideal plant) acts at the
//!   `torso_top` point. rapier keeps forces until they are reset, so both are reset and
//!   re-applied at every engine step, in the links' current orientation.
//! - Stepping: one [`RapierPlant::step`] is one controller tick of `dt`: `substeps` engine steps
//!   (`PhysicsPipeline::step`), each with `solver_iterations` solver substeps.
//! - Outputs: [`RapierPlant::q`], [`RapierPlant::v`], the contact wrenches in the ideal plant's
//!   Gamma layout ([`RapierPlant::contact_wrenches`], the tick's mean from the engine's contact
//!   impulses), the same [`Readings`] as the ideal plant, and per tick which contacts touch, how
//!   far they slid, lift-offs and foot rolls ([`RapierStepReport`]).
//!
//! Limits: rapier's contacts are soft constraints (see [`RapierSettings::contact_frequency`]):
//! at the default stiffness a loaded contact rests a few micrometres deep, and the contact
//! forces carry a little solver noise (~1e-3 N standing still). The joints stop at the model's
//! limits ([`RapierSettings::joint_stops`]; the ideal plant's joints have no stops). rapier's
//! multibody integrator is first order (semi-implicit Euler with an implicit
//! gyroscopic/Coriolis term), so the integration step must stay small. The
//! cost is rapier's: about 0.3 ms of CPU per 1 ms tick at the defaults (three quarters of it
//! re-assembling the multibody's mass matrix at every solver substep). The plant is not
//! `Clone` (rapier's pipeline is not).
//!
//! # Examples
//! ```
//! use exo_sim::plants::Inputs;
//! use exo_sim::plants::rapier::{RapierPlant, RapierSettings};
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/exo_nominal.urdf");
//! let model = exo_dynamics::Model::from_urdf_file(urdf, exo_dynamics::urdf::Base::Floating).unwrap();
//! let mut plant = RapierPlant::new(&model, RapierSettings::default()).unwrap();
//! let mut data = exo_dynamics::Data::new(&model);
//! let q = exo_sim::model_summary::standing_configuration(&model, &mut data).unwrap();
//! plant.set_state(&q, &[0.0; 18], 0.0).unwrap();
//! let report = plant.step(&Inputs::new(&[0.0; 12], &[0.0; 3])).unwrap();
//! assert!(report.touching.right_foot && report.touching.left_foot && !report.touching.seat);
//! let gamma = plant.contact_wrenches();
//! assert!(gamma[2] + gamma[8] > 0.0); // the ground carries the exo-system
//! ```

pub mod colliders;
pub mod contacts;
pub mod convert;
mod loop_adapter;
mod multibody;
mod settings;

pub use contacts::{ContactEvents, Touching};
pub use loop_adapter::RapierLoop;
pub use settings::{RapierSettings, SEAT_BALL_RADIUS, SOLE_THICKNESS};

use exo_dynamics::{Data, FrameId, Model, Se3};
use nalgebra::{DMatrix, Matrix3, Vector3};
use rapier3d_f64::dynamics::{MultibodyJoint, RigidBodySet};
use rapier3d_f64::pipeline::PhysicsWorld;

use crate::plants::error::{copy_checked, frame, BuildError, PlantError};
use crate::plants::readings::{Readings, SensorSource, SoleSensors};
use crate::plants::wrenches::GAMMA_LEN;
use crate::plants::Inputs;
use colliders::{BodyFrame, Colliders, PAIRS};
use multibody::{Rig, NB, NJ};

/// Number of generalised coordinates.
pub const NQ: usize = exo_dynamics::EXO_NQ;

/// What happened during one [`RapierPlant::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierStepReport {
    /// The time at the end, s.
    pub t: f64,
    /// The contacts that carried force in the tick's last engine step.
    pub touching: Touching,
    /// Slip, contacts lost and made, foot tilt and rolls during the tick.
    pub events: ContactEvents,
    /// The deepest penetration of a contact at the tick's end, m.
    pub penetration: f64,
}

/// The exo-system on rapier (module docs).
pub struct RapierPlant {
    model: Model,
    settings: RapierSettings,
    world: PhysicsWorld,
    rig: Rig,
    colliders: Colliders,
    data: Data,
    /// The reference frames of the three contacts (right sole, left sole, sitting point).
    frames: [BodyFrame; PAIRS],
    torso_top: BodyFrame,
    imu: FrameId,
    /// Right, left.
    soles: [SoleSensors; 2],
    q: [f64; NQ],
    v: [f64; NQ],
    t: f64,
    gamma: [f64; GAMMA_LEN],
    touching: Touching,
    slip: [f64; PAIRS],
    penetration: f64,
}

impl std::fmt::Debug for RapierPlant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierPlant")
            .field("settings", &self.settings)
            .field("t", &self.t)
            .field("q", &self.q)
            .field("v", &self.v)
            .field("touching", &self.touching)
            .finish_non_exhaustive()
    }
}

impl RapierPlant {
    /// A rapier plant of `model` (the exo-system's 18 coordinates and frames) on the ground and
    /// seat of `settings`. Its state starts at q = 0, v = 0, t = 0 (the feet below the ground):
    /// set it with [`RapierPlant::set_state`] before stepping.
    pub fn new(model: &Model, settings: RapierSettings) -> Result<Self, BuildError> {
        settings.validate()?;
        let g = settings.gravity.map_or(*model.gravity(), Vector3::from);
        let mut world = PhysicsWorld::new();
        world.gravity = convert::vector(&g);
        world.integration_parameters = settings.integration_parameters();
        let rig = Rig::build(model, &mut world, settings.joint_stops)?;
        let colliders = Colliders::build(model, &rig, &settings, &mut world)?;
        // rapier would compute the bodies' mass properties (the model's, the colliders have
        // none) at the first step; now, so that they are there before it.
        for h in rig.bodies {
            world.bodies[h].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let frames = [
            BodyFrame::new(model, "r_sole")?,
            BodyFrame::new(model, "l_sole")?,
            BodyFrame::new(model, "sitting_point")?,
        ];
        let mut plant = Self {
            model: model.clone(),
            settings,
            world,
            rig,
            colliders,
            data: Data::new(model),
            frames,
            torso_top: BodyFrame::new(model, "torso_top")?,
            imu: frame(model, "imu")?,
            soles: [SoleSensors::new(model, "r")?, SoleSensors::new(model, "l")?],
            q: [0.0; NQ],
            v: [0.0; NQ],
            t: 0.0,
            gamma: [0.0; GAMMA_LEN],
            touching: Touching::default(),
            slip: [0.0; PAIRS],
            penetration: 0.0,
        };
        plant.set_state(&[0.0; NQ], &[0.0; NQ], 0.0)?;
        Ok(plant)
    }

    /// The plant's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &RapierSettings {
        &self.settings
    }

    /// Positions q (18), our coordinates.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Velocities v = qdot (18).
    pub fn v(&self) -> &[f64] {
        &self.v
    }

    /// Simulated time, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The contacts that carried force in the last engine step (none before the first step).
    pub fn touching(&self) -> Touching {
        self.touching
    }

    /// The horizontal distance each contact point has slid while touching since construction
    /// or the last [`RapierPlant::set_state`], m, `[right foot, left foot, seat]`.
    pub fn slip_distance(&self) -> [f64; 3] {
        self.slip
    }

    /// The deepest penetration of a contact after the last engine step, m.
    pub fn penetration(&self) -> f64 {
        self.penetration
    }

    /// The contact wrenches on the exo-system in the ideal plant's Gamma layout
    /// ([`crate::plants::Wrenches`]): right foot `[F; M]`, left foot `[F; M]` (N, N m, world
    /// axes, moment about the sole frame's origin), seat `F` (N, world axes). The mean over the
    /// last tick: the engine's contact impulses summed over its engine steps, over `dt`. Zero
    /// before the first step.
    pub fn contact_wrenches(&self) -> [f64; GAMMA_LEN] {
        self.gamma
    }

    /// Sets the state (our coordinates) and time. Contacts are re-detected at the next step;
    /// the slip distances restart from zero.
    pub fn set_state(&mut self, q: &[f64], v: &[f64], t: f64) -> Result<(), PlantError> {
        let mut qs = [0.0; NQ];
        let mut vs = [0.0; NQ];
        copy_checked("q", q, &mut qs)?;
        copy_checked("v", v, &mut vs)?;
        if !t.is_finite() {
            return Err(PlantError::Argument { arg: "t", value: t, rule: "must be finite" });
        }
        let nu = convert::root_velocity(&qs, &vs, &self.rig.root_com);
        let rig = &self.rig;
        let bodies = &mut self.world.bodies;
        let root = rig.rapier_pose(0, &convert::base_pose(&qs));
        bodies[rig.bodies[0]].set_position(convert::pose(&root), true);
        let mb = rig.multibody_in(&mut self.world.multibody_joints)?;
        for k in 0..NJ {
            let link = mb.link_mut(rig.links[1 + k]).ok_or(MISSING_LINK)?;
            let data = link.joint.data;
            link.joint = MultibodyJoint::new(data, false);
            link.joint.apply_displacement(&[qs[6 + k]]);
        }
        let ids: Vec<usize> = (0..NJ).filter_map(|k| mb.link(rig.links[1 + k]).map(|l| l.assembly_id())).collect();
        let mut gv = mb.generalized_velocity_mut();
        gv.rows_mut(0, 6).copy_from_slice(&nu);
        for (k, id) in ids.into_iter().enumerate() {
            gv[id] = vs[6 + k];
        }
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        self.q = qs;
        self.v = vs;
        self.t = t;
        self.gamma = [0.0; GAMMA_LEN];
        self.touching = Touching::default();
        self.slip = [0.0; PAIRS];
        self.penetration = 0.0;
        Ok(())
    }

    /// One controller tick of `settings.dt`: `settings.substeps` engine steps with the inputs
    /// held (module docs). On an error the engine may have advanced part of the tick while
    /// q, v and t still hold the tick's start; call [`RapierPlant::set_state`] to go on.
    pub fn step(&mut self, inputs: &Inputs<'_>) -> Result<RapierStepReport, PlantError> {
        let mut tau = [0.0; NJ];
        let mut zeta = [0.0; 3];
        copy_checked("u", inputs.u, &mut tau)?;
        copy_checked("zeta", inputs.zeta, &mut zeta)?;
        if let Some(extra) = inputs.joint_torque {
            let mut x = [0.0; NJ];
            copy_checked("joint_torque", extra, &mut x)?;
            tau.iter_mut().zip(x).for_each(|(t, x)| *t += x);
        }
        let before = self.touching;
        let mut sum = [0.0; GAMMA_LEN];
        let mut slip = [0.0; PAIRS];
        let mut touching = [false; PAIRS];
        let mut points = self.contact_points();
        for _ in 0..self.settings.substeps {
            self.apply_inputs(&tau, &Vector3::from(zeta));
            self.world.step();
            let now = self.contact_points();
            let mut deepest = 0.0_f64;
            for k in 0..PAIRS {
                let c = &self.colliders;
                let r = contacts::read(&self.world, c.person[k], c.surface[k], &now[k]);
                let base = 6 * k;
                for i in 0..3 {
                    sum[base + i] += r.impulse[i];
                    if k < 2 {
                        sum[base + 3 + i] += r.moment[i];
                    }
                }
                touching[k] = r.normal > 0.0;
                deepest = deepest.max(r.penetration);
                if touching[k] {
                    slip[k] += (now[k] - points[k]).xy().norm();
                }
            }
            self.penetration = deepest;
            points = now;
        }
        let t_end = self.t + self.settings.dt;
        let (q, v) = self.read_state(t_end)?;
        self.q = q;
        self.v = v;
        self.t = t_end;
        let dt = self.settings.dt;
        self.gamma = sum.map(|x| x / dt);
        self.touching = Touching::from_array(touching);
        for (total, s) in self.slip.iter_mut().zip(slip) {
            *total += s;
        }
        let (b, a) = (before.to_array(), touching);
        let lost = Touching::from_array(std::array::from_fn(|k| b[k] && !a[k]));
        let made = Touching::from_array(std::array::from_fn(|k| a[k] && !b[k]));
        let tilt = [self.sole_tilt(0), self.sole_tilt(1)];
        let events = ContactEvents { slip, lost, made, tilt, rolled: tilt.map(|x| x > self.settings.tilt_threshold) };
        Ok(RapierStepReport { t: t_end, touching: self.touching, events, penetration: self.penetration })
    }

    /// Brings the contacts to rest at the current state under `inputs` without moving it:
    /// `steps` engine steps, each from the same q, v and t, so that rapier's contact solver
    /// warm-starts from the last step's impulses and its impulses converge to the ones that
    /// hold this state. A state set by [`RapierPlant::set_state`] starts from zero impulses,
    /// which ring through the first ticks (up to 2 N m of sole torsion on a seated start);
    /// a person already seated in the exoskeleton has settled contacts. The slip distances and
    /// the last tick's wrenches are those of the state set, not of these steps.
    pub fn preload(&mut self, inputs: &Inputs<'_>, steps: usize) -> Result<(), PlantError> {
        self.settle_steps(inputs, steps).map(|_| ())
    }

    /// [`RapierPlant::preload`] whose sensors then read the settled contacts: the wrenches and
    /// the touching set of the last of those steps. A person seated at rest before the run
    /// loads the force sensors (the ideal plant's first readings likewise).
    pub fn settle(&mut self, inputs: &Inputs<'_>, steps: usize) -> Result<(), PlantError> {
        if let Some((gamma, touching)) = self.settle_steps(inputs, steps)? {
            self.gamma = gamma;
            self.touching = touching;
        }
        Ok(())
    }

    /// `steps` engine steps from the current state, each put back; the last step's wrenches
    /// and touching set (none without a step).
    fn settle_steps(
        &mut self,
        inputs: &Inputs<'_>,
        steps: usize,
    ) -> Result<Option<([f64; GAMMA_LEN], Touching)>, PlantError> {
        let (q, v, t) = (self.q, self.v, self.t);
        let mut last = None;
        for _ in 0..steps {
            self.step(inputs)?;
            last = Some((self.gamma, self.touching));
            self.set_state(&q, &v, t)?;
        }
        Ok(last)
    }

    /// The sensors at the current state: joint encoders, the IMU (`imu` frame), the foot force
    /// sensors from the last tick's mean contact wrenches (Fz, Mx, My about the sole centre in
    /// sole axes, split over the four corners as the ideal plant does) and the seat's vertical
    /// force while the seat touches. Before the first step (or [`RapierPlant::settle`]) the forces are zero.
    pub fn read_sensors(&mut self) -> Result<Readings, PlantError> {
        let g = &self.gamma;
        let reading = SensorSource {
            q: &self.q,
            v: &self.v,
            t: self.t,
            imu: self.imu,
            soles: &self.soles,
            wrenches: [[g[0], g[1], g[2], g[3], g[4], g[5]], [g[6], g[7], g[8], g[9], g[10], g[11]]],
            seat_force: self.touching.seat.then_some(g[14]),
        };
        Ok(reading.read(&self.model, &mut self.data)?)
    }

    /// The multibody's mass matrix at the current state in our coordinates,
    /// `T^T M_rapier T` ([`convert::velocity_map`]), assembled by rapier (18 x 18).
    pub fn mass_matrix(&mut self) -> Result<DMatrix<f64>, PlantError> {
        let rig = &self.rig;
        let bodies = &mut self.world.bodies;
        let mb = rig.multibody_in(&mut self.world.multibody_joints)?;
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);
        // Assembles M (with armature, here zero) at dt = 0: no damping or spring terms.
        mb.dof_inverse_inertia(bodies);
        let (p, l, u) = mb.inv_augmented_mass().clone().unpack();
        let mut m = l * u;
        p.inv_permute_rows(&mut m);
        // rapier's coordinate order (root, then each link's assembly id) to ours.
        let mut order = [0; NQ];
        for (i, o) in order.iter_mut().enumerate().take(6) {
            *o = i;
        }
        for k in 0..NJ {
            order[6 + k] = mb.link(rig.links[1 + k]).ok_or(MISSING_LINK)?.assembly_id();
        }
        let ours = DMatrix::from_fn(NQ, NQ, |i, j| m[(order[i], order[j])]);
        let t = convert::velocity_map(&self.q, &rig.root_com);
        Ok(t.transpose() * ours * t)
    }

    /// The world positions of the three contacts' reference points (sole frames' origins and
    /// the sitting point) from the bodies' current poses.
    fn contact_points(&self) -> [Vector3<f64>; PAIRS] {
        self.frames.map(|f| frame_pose(&self.world.bodies, &self.rig, &f).translation)
    }

    /// Resets every body's forces and applies the joint torques and the user force for the
    /// bodies' current poses.
    fn apply_inputs(&mut self, tau: &[f64; NJ], zeta: &Vector3<f64>) {
        let (rig, bodies) = (&self.rig, &mut self.world.bodies);
        for h in rig.bodies {
            bodies[h].reset_forces(false);
            bodies[h].reset_torques(false);
        }
        for k in 0..NJ {
            let child = rig.bodies[1 + k];
            let axis = convert::matrix(*bodies[child].rotation()) * rig.axes[k];
            let torque = convert::vector(&(axis * tau[k]));
            bodies[child].add_torque(torque, false);
            bodies[rig.bodies[rig.parent[k]]].add_torque(-torque, false);
        }
        let top = frame_pose(bodies, rig, &self.torso_top);
        let force = top.rotation * zeta;
        let torso = &mut bodies[rig.bodies[self.torso_top.slot]];
        // The moment about the body's current centre of mass (rapier's own stored one may lag
        // the last solver substep).
        let com = convert::se3(torso.position()).act_point(&convert::vector3(torso.local_center_of_mass()));
        torso.add_force(convert::vector(&force), false);
        torso.add_torque(convert::vector(&(top.translation - com).cross(&force)), false);
    }

    /// q and v from the multibody's state; errors if it is not finite, has blown up
    /// ([`DIVERGED_M`], [`DIVERGED_RATE`]) or is at the Euler singularity.
    fn read_state(&self, t: f64) -> Result<([f64; NQ], [f64; NQ]), PlantError> {
        let mb = self.rig.multibody(&self.world.multibody_joints)?;
        let root = mb.link(self.rig.links[0]).ok_or(MISSING_LINK)?;
        let mut q = [0.0; NQ];
        let mut v = [0.0; NQ];
        let torso = convert::se3(root.local_to_world()).compose(&Se3::new(Matrix3::identity(), -self.rig.offsets[0]));
        q[..6].copy_from_slice(&convert::base_coordinates(&torso, &self.q));
        let gv = mb.generalized_velocity();
        for k in 0..NJ {
            let link = mb.link(self.rig.links[1 + k]).ok_or(MISSING_LINK)?;
            q[6 + k] = link.joint().coords()[3];
            v[6 + k] = gv[link.assembly_id()];
        }
        let nu: Vec<f64> = gv.rows(0, 6).iter().copied().collect();
        let rates =
            convert::base_rates(&q, &nu, &self.rig.root_com).ok_or(PlantError::EulerSingular { pitch: q[4], t })?;
        v[..6].copy_from_slice(&rates);
        let bounded = q[..3].iter().all(|x| x.abs() <= DIVERGED_M) && v.iter().all(|x| x.abs() <= DIVERGED_RATE);
        if q.iter().chain(&v).all(|x| x.is_finite()) && bounded {
            Ok((q, v))
        } else {
            Err(PlantError::Diverged { how: DIVERGED, t })
        }
    }

    /// Sole `k`'s tilt from the ground plane, rad.
    fn sole_tilt(&self, k: usize) -> f64 {
        let z = frame_pose(&self.world.bodies, &self.rig, &self.frames[k]).rotation.column(2).into_owned();
        z.z.clamp(-1.0, 1.0).acos()
    }
}

/// A base this far from the origin in any axis, m, has left the world the plant models: rapier's
/// multibody has blown up (a fall on a contact that gave way once slid a foot 6e32 m before the
/// Euler singularity stopped it).
const DIVERGED_M: f64 = 100.0;
/// A rate above this (m/s or rad/s) in any coordinate is no person's motion; the same blow-up.
const DIVERGED_RATE: f64 = 1.0e3;
/// [`PlantError::Diverged`]'s `how` on this plant.
const DIVERGED: &str = "the rapier state diverged (non-finite, the base over 100 m out or a rate over 1e3)";

const MISSING_LINK: PlantError = PlantError::Engine("a multibody link is gone");

/// The world pose of a body frame from its body's current pose.
fn frame_pose(bodies: &RigidBodySet, rig: &Rig, f: &BodyFrame) -> Se3 {
    rig.body_pose(bodies, f.slot).compose(&f.placement)
}

const _: () = assert!(NB == 1 + NJ && NQ == 6 + NJ);
