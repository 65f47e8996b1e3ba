//! exo-dynamics: hand-written rigid-body dynamics for trees of 1-DoF joints, the model of the
//! exo-system of Mungai & Grizzle (2021), eq. 1-2.
//!
//! [`Model`] is immutable (topology, joint axes, placements, inertias, frames); [`Data`] is
//! a workspace sized once from it. The algorithms are free functions over
//! `(&Model, &mut Data, q, v, ...)` that allocate nothing: [`rnea`], [`nonlinear_effects`],
//! [`gravity_torques`], [`crba`], [`aba`], [`forward_kinematics`], [`frame_placement`],
//! [`frame_velocity`], [`frame_jacobian`], [`frame_jdot_qdot`], [`frames_jdot_qdot`], [`point_jacobian`],
//! [`point_jdot_qdot`], [`center_of_mass`], [`com_jacobian`], [`com_jdot_qdot`],
//! [`kinetic_energy`], [`potential_energy`].
//!
//! A floating base is six virtual joints (Px, Py, Pz, Rz, Ry, Rx: ZYX Euler angles) ahead of
//! the root body, so `q` has the paper's eq. 3 coordinates and D(q) is the paper's D. Like any
//! Euler chain it is singular at pitch = +-pi/2 (there [`aba`] fails with
//! [`DynError::SingularInertia`]); sit-to-stand stays far from it.
//! The core is `#![no_std]` (with `alloc` for building models); URDF loading is the `urdf`
//! feature.
//!
//! # Allocation
//! A [`Model`] and a [`Data`] are sized to their tree when built and allocate nothing after.
//! They are heap vectors, not fixed-capacity arrays: what a firmware's one-time init arena must
//! hold for them, measured on the exo's 18-coordinate model (19 bodies, 40 frames) decoded from
//! its firmware image ([`model_image::decode`]; tests/alloc_free.rs): the `Model` keeps 19 324
//! bytes (the bodies' joints, placements, inertias, limits and names, the frames and their
//! names), each `Data` 20 504 bytes (the per-body poses, velocities, accelerations, forces and
//! articulated inertias, and the 18 x 18 mass matrix).
//!
//! # Examples
//! ```
//! use exo_dynamics::{crba, Data, Joint, JointKind, JointLimits, ModelBuilder, Inertia, Se3};
//! use nalgebra::{Matrix3, Vector3};
//! let mut b = ModelBuilder::new();
//! let j = b.add_joint(0, "hinge", Joint::new(JointKind::Revolute, Vector3::y()).unwrap(),
//!                     Se3::IDENTITY, JointLimits::default()).unwrap();
//! b.add_inertia(j, &Inertia::new(2.0, Vector3::new(0.0, 0.0, -0.5), Matrix3::zeros())).unwrap();
//! let model = b.build();
//! let mut data = Data::new(&model);
//! let d = crba(&model, &mut data, &[0.3]).unwrap();
//! assert!((d[(0, 0)] - 0.5).abs() < 1e-12); // m l^2
//! ```
#![no_std]
#![warn(missing_docs)]
// Library code does not panic (DESIGN.md, "Errors"): no unwrap, expect, panic or unchecked
// indexing outside the tests; the few indexings kept carry the invariant that makes them safe.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

mod aba;
mod com;
mod crba;
mod data;
mod energy;
mod error;
mod frames;
mod joint;
mod kinematics;
mod model;
pub mod model_image;
mod rnea;
pub mod spatial;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use aba::aba;
pub use com::{center_of_mass, com_jacobian, com_jdot_qdot};
pub use crba::crba;
pub use data::Data;
pub use energy::{kinetic_energy, potential_energy};
pub use error::DynError;
pub use frames::{
    frame_jacobian, frame_jdot_qdot, frame_placement, frame_velocity, frames_jdot_qdot, point_jacobian, point_jdot_qdot,
};
pub use joint::{Joint, JointKind};
pub use kinematics::forward_kinematics;
pub use model::{
    Frame, FrameId, JointLimits, Model, ModelBuilder, EXO_JOINT_ORDER, EXO_NQ, EXO_NU, FLOATING_BASE_JOINTS,
};
pub use rnea::{gravity_torques, nonlinear_effects, rnea};
pub use spatial::{Force, Inertia, Motion, Se3};
