//! The immutable description of a kinematic tree: joints, placements, body inertias, limits
//! and named frames. Built once by [`ModelBuilder`] (or the URDF loader); algorithms read it
//! and write only into a [`crate::Data`].
//!
//! Index 0 is the fixed "universe"; joints are numbered from 1 with every parent numbered
//! before its children, and joint `i` moves coordinate `i - 1` of `q` and `v`.

use crate::error::DynError;
use crate::joint::{Joint, JointKind};
use crate::spatial::{Inertia, Se3};
use alloc::string::String;
use alloc::vec::Vec;
use core::sync::atomic::{AtomicUsize, Ordering};
use nalgebra::Vector3;

/// Source of [`Model`] ids, so that a [`crate::Data`] is only used with its own model.
static NEXT_MODEL_ID: AtomicUsize = AtomicUsize::new(1);

/// Index of a frame of the model (see [`Model::frame_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// Position, velocity and effort limits of one joint (infinite where there are none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m).
    pub lower: f64,
    /// Highest position (rad or m).
    pub upper: f64,
    /// Largest absolute effort (N m or N).
    pub effort: f64,
    /// Largest absolute velocity (rad/s or m/s).
    pub velocity: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self { lower: f64::NEG_INFINITY, upper: f64::INFINITY, effort: f64::INFINITY, velocity: f64::INFINITY }
    }
}

/// A named frame rigidly attached to a joint's body (a URDF link, a sole, a sensor...).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Its name (the URDF link name).
    pub name: String,
    /// The joint whose body carries it (0: the universe).
    pub parent: usize,
    /// Its pose in that body's frame.
    pub placement: Se3,
    /// The mass of the URDF link it stands for (already part of its body's inertia), kg.
    pub mass: f64,
}

/// The names of the six virtual joints of a floating base, in `q` order (x, y, z, then the
/// ZYX Euler angles yaw, pitch, roll of the root body).
pub const FLOATING_BASE_JOINTS: [&str; 6] = ["base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll"];

/// The exo-system's coordinates `q` (DESIGN.md; the paper's eq. 3 completed with the right
/// sagittal ankle): the floating base, then each leg from the hip down, left then right.
/// The one table of this order: everything else asks it by name.
pub const EXO_JOINT_ORDER: [&str; 18] = [
    "base_x",
    "base_y",
    "base_z",
    "base_yaw",
    "base_pitch",
    "base_roll",
    "l_hip_frontal",
    "l_hip_transverse",
    "l_hip_sagittal",
    "l_knee",
    "l_ankle_sagittal",
    "l_ankle_henke",
    "r_hip_frontal",
    "r_hip_transverse",
    "r_hip_sagittal",
    "r_knee",
    "r_ankle_sagittal",
    "r_ankle_henke",
];

/// The exo-system's generalised coordinates, and as many rates (an Euler-angle base): 18.
pub const EXO_NQ: usize = EXO_JOINT_ORDER.len();
/// Its actuated joints, every coordinate after the floating base (the length of u): 12.
pub const EXO_NU: usize = EXO_NQ - FLOATING_BASE_JOINTS.len();

/// What the algorithms read of joint `i` and the body it moves (index 0: the universe).
#[derive(Debug, Clone)]
pub(crate) struct TreeEntry {
    /// The parent joint, below `i` ([`ModelBuilder::add_joint`] checks it; 0 for the universe).
    pub parent: usize,
    /// The 1-DoF joint.
    pub joint: Joint,
    /// Its placement in the parent body.
    pub placement: Se3,
    /// Whether `placement` has an identity rotation (saves work in `Joint::placed`).
    pub rot_identity: bool,
    /// Whether the body's world rotation is the identity in every configuration (the bodies of
    /// a chain of prismatic joints from the universe, such as a floating base's x, y, z).
    pub world_rot_identity: bool,
    /// The body's inertia.
    pub inertia: Inertia,
}

/// An immutable kinematic tree of 1-DoF joints with rigid bodies.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) names: Vec<String>,
    /// The constants of each joint and its body, in one array so that a walk over the tree reads
    /// them together and needs no indexing.
    pub(crate) tree: Vec<TreeEntry>,
    /// The parents again, packed: the chain walks (CRBA's ancestors, the Jacobians' supports)
    /// follow them one load after another, and a packed array keeps that chain short.
    pub(crate) parents: Vec<usize>,
    pub(crate) limits: Vec<JointLimits>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) floating_base: bool,
    pub(crate) mass: f64,
    /// Identifies this model to the [`crate::Data`] built for it.
    pub(crate) id: usize,
}

impl Model {
    /// Number of position coordinates (equal to [`Model::nv`]: every joint is 1-DoF).
    pub fn nq(&self) -> usize {
        self.tree.len() - 1
    }

    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.tree.len() - 1
    }

    /// Number of joints including the universe (index 0).
    pub fn njoints(&self) -> usize {
        self.tree.len()
    }

    /// Whether the first six joints are the virtual floating base of [`FLOATING_BASE_JOINTS`].
    pub fn has_floating_base(&self) -> bool {
        self.floating_base
    }

    /// Joint names in `q` order (the universe excluded).
    pub fn joint_names(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.names.iter().skip(1).map(String::as_str)
    }

    /// The `q` index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.names.iter().skip(1).position(|n| n == name)
    }

    /// The parent joint of joint `i` (0: the universe).
    pub fn parent(&self, i: usize) -> Option<usize> {
        if i == 0 {
            None
        } else {
            self.tree.get(i).map(|e| e.parent)
        }
    }

    /// The 1-DoF joint `i` (1-based; 0 is the universe).
    pub fn joint(&self, i: usize) -> Option<&Joint> {
        if i == 0 {
            None
        } else {
            self.tree.get(i).map(|e| &e.joint)
        }
    }

    /// The placement of joint `i` in its parent's body frame.
    pub fn placement(&self, i: usize) -> Option<&Se3> {
        self.tree.get(i).map(|e| &e.placement)
    }

    /// The inertia of the body that joint `i` moves (index 0: bodies fixed to the universe).
    pub fn inertia(&self, i: usize) -> Option<&Inertia> {
        self.tree.get(i).map(|e| &e.inertia)
    }

    /// Limits of the joint at `q` index `k`.
    pub fn limits(&self, k: usize) -> Option<&JointLimits> {
        self.limits.get(k + 1)
    }

    /// All named frames.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame called `name`.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name).map(FrameId)
    }

    /// The frame with index `id`.
    pub fn frame(&self, id: FrameId) -> Result<&Frame, DynError> {
        self.frames.get(id.0).ok_or(DynError::UnknownFrame { index: id.0 })
    }

    /// Total mass of the moving bodies (mass welded to the universe excluded), kg.
    pub fn total_mass(&self) -> f64 {
        self.mass
    }

    /// Gravity in the world frame, m/s^2.
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.gravity
    }

    /// Checks that the joints are exactly `order`, in `q` order; the error names the first
    /// index that differs and the joint `order` has there.
    pub fn check_joint_order(&self, order: &[&'static str]) -> Result<(), DynError> {
        let names = self.names.get(1..).unwrap_or_default();
        match (0..order.len().max(names.len())).find(|&k| names.get(k).map(String::as_str) != order.get(k).copied()) {
            None => Ok(()),
            Some(index) => Err(DynError::JointOrder { index, expected: order.get(index).copied() }),
        }
    }
}

/// One moving body of the tree as the algorithms walk it (see [`Model::bodies`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Body<'m> {
    /// Its joint's index (1..njoints); coordinate `index - 1` of `q` and `v`.
    pub index: usize,
    /// The parent joint, always below `index` ([`ModelBuilder::add_joint`] checks it).
    pub parent: usize,
    /// The joint that moves it.
    pub joint: &'m Joint,
    /// The joint's placement in the parent body.
    pub placement: &'m Se3,
    /// Whether `placement` has an identity rotation.
    pub rot_identity: bool,
    /// The body's inertia.
    pub inertia: &'m Inertia,
}

impl Model {
    /// The moving bodies in index order, every parent before its children (`.rev()`: children
    /// first): a walk over the tree without indexing.
    #[inline]
    pub(crate) fn bodies(&self) -> impl DoubleEndedIterator<Item = Body<'_>> + ExactSizeIterator + '_ {
        self.tree.iter().enumerate().skip(1).map(|(index, e)| Body {
            index,
            parent: e.parent,
            joint: &e.joint,
            placement: &e.placement,
            rot_identity: e.rot_identity,
            inertia: &e.inertia,
        })
    }

    /// The inertias of every body, the universe's (index 0) first.
    pub(crate) fn inertias(&self) -> impl Iterator<Item = &Inertia> + '_ {
        self.tree.iter().map(|e| &e.inertia)
    }

    /// The parent of joint `i`, for the chain walks from a body up to the universe. `i` is a
    /// body index the algorithms hold (below `njoints`), so the error is unreachable; it
    /// stands in for a panic.
    #[inline]
    pub(crate) fn parent_of(&self, i: usize) -> Result<usize, DynError> {
        self.parents.get(i).copied().ok_or_else(|| crate::error::cold(DynError::UnknownJoint { index: i }))
    }

    /// Whether body `i`'s world rotation is the identity in every configuration.
    #[inline]
    pub(crate) fn world_rot_identity(&self, i: usize) -> Result<bool, DynError> {
        self.tree
            .get(i)
            .map(|e| e.world_rot_identity)
            .ok_or_else(|| crate::error::cold(DynError::UnknownJoint { index: i }))
    }
}

/// Builds a [`Model`] joint by joint; [`ModelBuilder::build`] freezes it.
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    model: Model,
}

impl Default for ModelBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl ModelBuilder {
    /// An empty tree (only the universe) with gravity -9.81 z.
    pub fn new() -> Self {
        Self {
            model: Model {
                names: alloc::vec![String::from("universe")],
                tree: alloc::vec![TreeEntry {
                    parent: 0,
                    joint: Joint::UNIVERSE,
                    placement: Se3::IDENTITY,
                    rot_identity: true,
                    world_rot_identity: true,
                    inertia: Inertia::ZERO,
                }],
                parents: alloc::vec![0],
                limits: alloc::vec![JointLimits::default()],
                frames: Vec::new(),
                gravity: Vector3::new(0.0, 0.0, -9.81),
                floating_base: false,
                mass: 0.0,
                id: 0,
            },
        }
    }

    /// Sets gravity (world frame, m/s^2).
    pub fn gravity(&mut self, g: Vector3<f64>) -> &mut Self {
        self.model.gravity = g;
        self
    }

    /// Adds the six virtual joints of a floating base (Px, Py, Pz, Rz, Ry, Rx, i.e. ZYX Euler
    /// angles) under the universe; must be called on an empty tree. Returns the joint whose
    /// body is the root body.
    pub fn floating_base(&mut self) -> Result<usize, DynError> {
        if self.model.tree.len() != 1 {
            return Err(DynError::FloatingBaseNotFirst);
        }
        let axes = [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::z(), Vector3::y(), Vector3::x()];
        let mut parent = 0;
        for (k, (name, axis)) in FLOATING_BASE_JOINTS.iter().zip(axes).enumerate() {
            let kind = if k < 3 { JointKind::Prismatic } else { JointKind::Revolute };
            let joint = Joint::new(kind, axis).ok_or(DynError::ZeroAxis { joint: k + 1 })?;
            parent = self.add_joint(parent, name, joint, Se3::IDENTITY, JointLimits::default())?;
        }
        self.model.floating_base = true;
        Ok(parent)
    }

    /// Adds a joint under `parent` (0: universe) at `placement` in the parent's body frame.
    /// Returns its index.
    pub fn add_joint(
        &mut self,
        parent: usize,
        name: &str,
        joint: Joint,
        placement: Se3,
        limits: JointLimits,
    ) -> Result<usize, DynError> {
        let m = &mut self.model;
        // This is the parent check.
        let parent_fixed = m.world_rot_identity(parent)?;
        let rot_identity = placement.rotation == nalgebra::Matrix3::identity();
        let fixed_rotation = rot_identity && joint.kind() == JointKind::Prismatic;
        m.tree.push(TreeEntry {
            parent,
            joint,
            placement,
            rot_identity,
            world_rot_identity: fixed_rotation && parent_fixed,
            inertia: Inertia::ZERO,
        });
        m.parents.push(parent);
        m.names.push(String::from(name));
        m.limits.push(limits);
        Ok(m.tree.len() - 1)
    }

    /// Adds `inertia` (given in the body frame of `joint`) to that body.
    pub fn add_inertia(&mut self, joint: usize, inertia: &Inertia) -> Result<(), DynError> {
        let valid = inertia.mass.is_finite()
            && inertia.mass >= 0.0
            && inertia.com.iter().all(|c| c.is_finite())
            && is_symmetric_psd(&inertia.inertia);
        if !valid {
            return Err(DynError::InvalidInertia { joint });
        }
        let body = self.model.tree.get_mut(joint).ok_or(DynError::UnknownJoint { index: joint })?;
        body.inertia = body.inertia.combined(inertia);
        Ok(())
    }

    /// Sets the inertia of `joint`'s body to `inertia` exactly (a decoded model's, whose bits
    /// [`ModelBuilder::add_inertia`]'s combination would move); checked as there.
    pub(crate) fn set_inertia(&mut self, joint: usize, inertia: Inertia) -> Result<(), DynError> {
        let body = self.model.tree.get_mut(joint).ok_or(DynError::UnknownJoint { index: joint })?;
        body.inertia = inertia;
        Ok(())
    }

    /// Whether the first six joints are [`FLOATING_BASE_JOINTS`], each under the one before.
    pub(crate) fn starts_with_floating_base(&self) -> bool {
        let m = &self.model;
        FLOATING_BASE_JOINTS
            .iter()
            .enumerate()
            .all(|(k, name)| m.names.get(k + 1).is_some_and(|n| n == name) && m.parents.get(k + 1) == Some(&k))
    }

    /// Records whether the model has a floating base (a decoded model's flag).
    pub(crate) fn mark_floating_base(&mut self, floating: bool) {
        self.model.floating_base = floating;
    }

    /// Adds a named frame on the body of `joint`.
    pub fn add_frame(&mut self, name: &str, joint: usize, placement: Se3) -> Result<FrameId, DynError> {
        self.push_frame(name, joint, placement, 0.0)
    }

    /// Adds a frame for a link whose inertia (of mass `mass`) was added to the body of
    /// `joint`; the mass is kept for reports.
    pub fn add_link_frame(&mut self, name: &str, joint: usize, placement: Se3, mass: f64) -> Result<FrameId, DynError> {
        self.push_frame(name, joint, placement, mass)
    }

    fn push_frame(&mut self, name: &str, joint: usize, placement: Se3, mass: f64) -> Result<FrameId, DynError> {
        if joint >= self.model.tree.len() {
            return Err(DynError::UnknownJoint { index: joint });
        }
        self.model.frames.push(Frame { name: String::from(name), parent: joint, placement, mass });
        Ok(FrameId(self.model.frames.len() - 1))
    }

    /// The number of joints so far (universe included).
    pub fn njoints(&self) -> usize {
        self.model.tree.len()
    }

    /// Freezes the model.
    pub fn build(mut self) -> Model {
        self.model.id = NEXT_MODEL_ID.fetch_add(1, Ordering::Relaxed);
        // Mass welded to the universe (a fixed base's root) has no dynamics and is left out of the
        // total, the CoM and the potential energy, as Pinocchio does.
        self.model.mass = self.model.tree.iter().skip(1).map(|e| e.inertia.mass).sum();
        self.model
    }
}

/// Whether `i` is finite, symmetric and positive semi-definite (to round-off).
pub(crate) fn is_symmetric_psd(i: &nalgebra::Matrix3<f64>) -> bool {
    if !i.iter().all(|x| x.is_finite()) {
        return false;
    }
    let scale = i.abs().max();
    if (i - i.transpose()).abs().max() > 1e-9 * scale {
        return false;
    }
    i.symmetric_eigenvalues().min() >= -1e-12 * scale
}
