//! The preallocated workspace of the algorithms: every buffer they write, sized once from a
//! [`Model`]. After [`Data::new`] no algorithm allocates.

use crate::error::{cold, DynError};
use crate::model::Model;
use crate::spatial::{Force, Motion, OriginInertia, Se3};
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

/// Workspace and results of the dynamics algorithms for one [`Model`].
///
/// Results land in buffers read by [`Data::tau`], [`Data::mass_matrix`] and [`Data::ddq`];
/// the rest is scratch. Body quantities are indexed by joint (0: the universe).
#[derive(Debug, Clone)]
pub struct Data {
    /// Joint torques of the last [`crate::rnea`] (or its variants), dim nv.
    pub(crate) tau: DVector<f64>,
    /// Joint-space inertia matrix D of the last [`crate::crba`], nv x nv, full and symmetric.
    pub(crate) mass_matrix: DMatrix<f64>,
    /// Joint accelerations of the last [`crate::aba`], dim nv.
    pub(crate) ddq: DVector<f64>,
    /// Body pose in its parent body (`liMi`).
    pub(crate) li_m_i: Vec<Se3>,
    /// Body pose in the world (`oMi`), valid for `kin_q` when `kin_valid`.
    pub(crate) o_m_i: Vec<Se3>,
    /// Body twist in the body frame.
    pub(crate) v: Vec<Motion>,
    /// Body spatial acceleration in the body frame.
    pub(crate) a: Vec<Motion>,
    /// Body force in the body frame (RNEA), or bias force (ABA).
    pub(crate) f: Vec<Force>,
    /// ABA: velocity-product acceleration `v x S qdot`.
    pub(crate) c: Vec<Motion>,
    /// ABA: articulated-body inertias.
    pub(crate) ia: Vec<Matrix6<f64>>,
    /// ABA: `IA S`.
    pub(crate) u_s: Vec<Vector6<f64>>,
    /// ABA: `1 / (S^T IA S)`.
    pub(crate) d_inv: Vec<f64>,
    /// ABA: `tau - S^T pA`.
    pub(crate) u: Vec<f64>,
    /// CRBA/Jacobians: joint motion subspace in world axes about the world origin.
    pub(crate) o_s: Vec<Motion>,
    /// CRBA: composite inertias about the world origin.
    pub(crate) o_ic: Vec<OriginInertia>,
    /// CoM: subtree mass.
    pub(crate) subtree_mass: Vec<f64>,
    /// CoM: subtree first moment of mass, world frame.
    pub(crate) subtree_mc: Vec<Vector3<f64>>,
    /// The q at which `o_m_i` was computed (`nv` entries), then the v of the velocity products
    /// (`nv` more; one buffer for both keeps `Data`, built on construction's stack, as small).
    pub(crate) kin_q: Vec<f64>,
    /// Whether `o_m_i` and `kin_q` are valid.
    pub(crate) kin_valid: bool,
    /// Whether `v` and `a` hold the velocity products (`kinematics::velocity_products`) at
    /// `kin_q` (both halves) and are valid (any pass that writes `v` or `a`, or recomputes
    /// the placements, clears it).
    pub(crate) vel_valid: bool,
    /// The id of the model this workspace was built for.
    pub(crate) model_id: usize,
}

impl Data {
    /// A workspace sized for `model` (all allocation happens here).
    pub fn new(model: &Model) -> Self {
        let n = model.njoints();
        let nv = model.nv();
        Self {
            tau: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
            li_m_i: vec![Se3::IDENTITY; n],
            o_m_i: vec![Se3::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            c: vec![Motion::ZERO; n],
            ia: vec![Matrix6::zeros(); n],
            u_s: vec![Vector6::zeros(); n],
            d_inv: vec![0.0; n],
            u: vec![0.0; n],
            o_s: vec![Motion::ZERO; n],
            o_ic: vec![OriginInertia::default(); n],
            subtree_mass: vec![0.0; n],
            subtree_mc: vec![Vector3::zeros(); n],
            kin_q: vec![0.0; 2 * nv],
            kin_valid: false,
            vel_valid: false,
            model_id: model.id,
        }
    }
}

/// Entry `i` of one of a [`Data`]'s buffers.
///
/// Every buffer has the length [`Data::new`] gave it from the model (njoints, or nv for the
/// coordinate vectors), the algorithms check that a `Data` is their model's before they touch
/// it, and they index bodies below njoints (parents below their children) and coordinates
/// below nv: the error is unreachable. It stands in for the panic of `xs[i]` at the same cost
/// (one bounds check, its failure branch marked cold so that the hot path is laid out and
/// inlined as with `xs[i]`).
#[inline(always)]
pub(crate) fn at<T>(xs: &[T], i: usize) -> Result<&T, DynError> {
    match xs.get(i) {
        Some(x) => Ok(x),
        None => Err(unreachable_index()),
    }
}

/// The mutable form of [`at`].
#[inline(always)]
pub(crate) fn at_mut<T>(xs: &mut [T], i: usize) -> Result<&mut T, DynError> {
    match xs.get_mut(i) {
        Some(x) => Ok(x),
        None => Err(unreachable_index()),
    }
}

/// Coordinate `k` of the input `arg` (`q`, `v`, ...), whose length the caller has checked
/// against nv (so the error, the length mismatch, is unreachable).
#[inline(always)]
pub(crate) fn coord(x: &[f64], arg: &'static str, k: usize) -> Result<f64, DynError> {
    match x.get(k) {
        Some(&xk) => Ok(xk),
        None => Err(cold(DynError::SizeMismatch { arg, expected: k + 1, got: x.len() })),
    }
}

/// The error of an index past a buffer of a [`Data`] (see [`at`]).
#[cold]
#[inline(never)]
fn unreachable_index() -> DynError {
    DynError::DataMismatch
}

impl Data {
    /// Joint torques of the last [`crate::rnea`], [`crate::nonlinear_effects`] or
    /// [`crate::gravity_torques`].
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// The joint-space inertia matrix of the last [`crate::crba`].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// Joint accelerations of the last [`crate::aba`].
    pub fn ddq(&self) -> &DVector<f64> {
        &self.ddq
    }
}
