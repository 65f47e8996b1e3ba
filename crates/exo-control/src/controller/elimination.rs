//! The contact wrenches and the accelerations as affine functions of x = [u; zeta]: DESIGN.md's
//! corrected eq. 33.
//!
//! With eq. 1, D qddot + h = B u + J_ext^T zeta + J^T Gamma (h = C qdot + G), and the contacts
//! held, J qddot + Jdot qdot = 0 (eq. 2), D^-1 by Cholesky (D = L L^T) and chi = (J D^-1 J^T)^-1:
//!
//! ```text
//! tau(x)   = B u + J_ext^T zeta - h
//! Gamma(x) = -chi [J D^-1 tau(x) + Jdot qdot]        = G0 + Gx x
//! qddot(x) = D^-1 [tau(x) + J^T Gamma(x)]            = a0 + Ax x
//! ```
//!
//! so `G0 = chi (J D^-1 h - Jdot qdot)`, `Gx = -chi J D^-1 [B, J_ext^T]`,
//! `a0 = -D^-1 h + D^-1 J^T G0`, `Ax = D^-1 [B, J_ext^T] + D^-1 J^T Gx`.
//! (The paper's b_eq writes `J^T chi J qdot` for `J^T chi Jdot qdot`; see DESIGN.md.)
//!
//! Contacts, rows in Gamma order: a foot is its sole frame's 6 rows (`[linear; angular]`, world
//! axes, at `r_sole` / `l_sole`), the chair the 3 linear rows of `sitting_point`. The user force
//! zeta is in torso axes at `torso_top`: its generalised force is J_top^T R zeta with J_top the
//! linear rows of the frame's Jacobian and R = Rz(yaw) Ry(pitch) Rx(roll) the torso's rotation,
//! so J_ext = R^T J_top.
//!
//! All matrices are fixed-size (nalgebra stack matrices): the contact rows are padded to
//! [`NC_MAX`] = 15 with zero rows (and the padded block of J D^-1 J^T with the identity, so the
//! padded Gamma entries are exactly zero). Allocation-free after [`ContactElimination::new`].

use core::mem::MaybeUninit;
use core::ptr::addr_of_mut;

use exo_dynamics::{crba, frame_jacobian, frame_placement, frames_jdot_qdot, nonlinear_effects, Data, FrameId, Model};
use nalgebra::{DMatrixViewMut, Matrix3, SMatrix, SVector, Vector3, Vector6};

use super::cholesky::LowerFactor;
use super::error::{check_finite, ControlError};
use super::exact_sum::{dot, dot2, full_dot, zero_times};
use crate::contact::Contact;

/// Generalised velocities of the exo model (columns of every Jacobian).
pub const NV: usize = exo_dynamics::EXO_NQ;
/// Actuated joints: torques u.
pub const NU: usize = exo_dynamics::EXO_NU;
/// QP variables x = [u (12); zeta (3)].
pub const NQP: usize = NU + 3;
/// The most contact constraints: both feet (6 each) and the chair (3).
pub const NC_MAX: usize = 15;

/// Frame names the controller looks up in the model.
const R_SOLE: &str = "r_sole";
const L_SOLE: &str = "l_sole";
pub(crate) const SITTING_POINT: &str = "sitting_point";
const TORSO_TOP: &str = "torso_top";

/// One contact of the domain: what it is, its frame and its first row in Gamma.
#[derive(Debug, Clone, Copy)]
struct Slot {
    contact: Contact,
    frame: FrameId,
    offset: usize,
}

/// A domain's contacts as the elimination walks them: their frames and rows in Gamma. The
/// stages of a motion share one [`ContactElimination`] and set their layout on it when they
/// start ([`ContactElimination::set_layout`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactLayout {
    slots: [Slot; 3],
    n_contacts: usize,
    nc: usize,
    torso_top: FrameId,
}

/// The dynamics terms of one domain at (q, qdot) and the affine maps x -> Gamma(x), x -> qddot(x)
/// (module docs). Built once per domain ([`ContactElimination::new`], which allocates the
/// dynamics [`Data`]); [`ContactElimination::update`] allocates nothing.
#[derive(Debug, Clone)]
pub struct ContactElimination {
    data: Data,
    layout: ContactLayout,
    /// D(q), 18 x 18.
    d: SMatrix<f64, NV, NV>,
    /// h = C(q, qdot) qdot + G(q).
    h: SVector<f64, NV>,
    /// J (nc rows, padded with zeros to 15).
    j: SMatrix<f64, NC_MAX, NV>,
    /// Jdot qdot (nc, padded).
    jdot_qdot: SVector<f64, NC_MAX>,
    /// J_ext = R^T J_top (3 x 18): J_ext^T zeta is the user force's generalised force.
    j_ext: SMatrix<f64, 3, NV>,
    rotation: Matrix3<f64>,
    positions: [Vector3<f64>; 3],
    /// The contact frames' rotations (frame axes to world).
    orientations: [Matrix3<f64>; 3],
    top: Vector3<f64>,
    g0: SVector<f64, NC_MAX>,
    gx: SMatrix<f64, NC_MAX, NQP>,
    a0: SVector<f64, NV>,
    ax: SMatrix<f64, NV, NQP>,
    /// Scratch for one frame Jacobian (column-major 6 x 18).
    frame_jac: SMatrix<f64, 6, NV>,
    /// D = L L^T.
    chol_d: LowerFactor<NV>,
    /// J D^-1 J^T (its padded block the identity).
    chol_m: LowerFactor<NC_MAX>,
    /// L^-1 J^T.
    w: SMatrix<f64, NV, NC_MAX>,
    /// L^-1 [B, J_ext^T].
    v: SMatrix<f64, NV, NQP>,
}

impl ContactLayout {
    /// The layout of `contacts` (Gamma order: right foot, left foot, then optionally the chair;
    /// each at most once) on the 18-coordinate exo `model`.
    pub(crate) fn new(model: &Model, contacts: &[Contact]) -> Result<Self, ControlError> {
        if model.nv() != NV || model.nq() != NV {
            return Err(ControlError::ModelDof { got: model.nv() });
        }
        model.check_joint_order(&exo_dynamics::EXO_JOINT_ORDER)?;
        let frame = |name: &'static str| model.frame_id(name).ok_or(ControlError::MissingFrame { name });
        let torso_top = frame(TORSO_TOP)?;
        let expected = [Contact::RightFoot, Contact::LeftFoot, Contact::Chair];
        if contacts.len() < 2 || contacts.len() > 3 {
            return Err(ControlError::Contacts { problem: "a domain needs both feet, and at most the chair besides" });
        }
        if contacts.iter().zip(expected).any(|(&c, e)| c != e) {
            return Err(ControlError::Contacts { problem: "not in Gamma order [right_foot, left_foot, chair]" });
        }
        let placeholder = Slot { contact: Contact::RightFoot, frame: torso_top, offset: 0 };
        let mut slots = [placeholder; 3];
        let mut offset = 0;
        for (k, &contact) in contacts.iter().enumerate() {
            let name = match contact {
                Contact::RightFoot => R_SOLE,
                Contact::LeftFoot => L_SOLE,
                Contact::Chair => SITTING_POINT,
            };
            slots[k] = Slot { contact, frame: frame(name)?, offset };
            offset += contact.dim();
        }
        Ok(ContactLayout { slots, n_contacts: contacts.len(), nc: offset, torso_top })
    }
}

impl ContactElimination {
    /// The elimination for a domain with `contacts` (Gamma order: right foot, left foot, then
    /// optionally the chair; each at most once) on the 18-coordinate exo `model`.
    pub fn new(model: &Model, contacts: &[Contact]) -> Result<Self, ControlError> {
        let layout = ContactLayout::new(model, contacts)?;
        let mut e = MaybeUninit::<Self>::uninit();
        // SAFETY: `e` is valid for writes and aligned; `write_in_place` writes every field.
        unsafe {
            Self::write_in_place(e.as_mut_ptr(), model, layout);
            Ok(e.assume_init())
        }
    }

    /// Writes the elimination of the checked `layout` on `model` into `dst`, field by field in
    /// place: the value (most of a workspace) never passes through the stack (construction's
    /// stack is part of a firmware's RAM). The same value as [`ContactElimination::new`]'s.
    ///
    /// # Safety
    /// `dst` must be valid for writes and aligned; what it held is overwritten, not dropped.
    pub(crate) unsafe fn write_in_place(dst: *mut Self, model: &Model, layout: ContactLayout) {
        // Every field is named here, so a field added and not written below does not compile.
        let _all_written = |e: &Self| {
            let Self {
                data: _,
                layout: _,
                d: _,
                h: _,
                j: _,
                jdot_qdot: _,
                j_ext: _,
                rotation: _,
                positions: _,
                orientations: _,
                top: _,
                g0: _,
                gx: _,
                a0: _,
                ax: _,
                frame_jac: _,
                chol_d: _,
                chol_m: _,
                w: _,
                v: _,
            } = e;
        };
        // SAFETY: the caller's: `dst` is valid for writes and aligned, so is each field's place.
        unsafe {
            addr_of_mut!((*dst).layout).write(layout);
            addr_of_mut!((*dst).data).write(Data::new(model));
            addr_of_mut!((*dst).d).write(SMatrix::zeros());
            addr_of_mut!((*dst).h).write(SVector::zeros());
            addr_of_mut!((*dst).j).write(SMatrix::zeros());
            addr_of_mut!((*dst).jdot_qdot).write(SVector::zeros());
            addr_of_mut!((*dst).j_ext).write(SMatrix::zeros());
            addr_of_mut!((*dst).rotation).write(Matrix3::identity());
            addr_of_mut!((*dst).positions).write([Vector3::zeros(); 3]);
            addr_of_mut!((*dst).orientations).write([Matrix3::identity(); 3]);
            addr_of_mut!((*dst).top).write(Vector3::zeros());
            addr_of_mut!((*dst).g0).write(SVector::zeros());
            addr_of_mut!((*dst).gx).write(SMatrix::zeros());
            addr_of_mut!((*dst).a0).write(SVector::zeros());
            addr_of_mut!((*dst).ax).write(SMatrix::zeros());
            addr_of_mut!((*dst).frame_jac).write(SMatrix::zeros());
            addr_of_mut!((*dst).chol_d).write(LowerFactor::new());
            addr_of_mut!((*dst).chol_m).write(LowerFactor::new());
            addr_of_mut!((*dst).w).write(SMatrix::zeros());
            addr_of_mut!((*dst).v).write(SMatrix::zeros());
        }
    }

    /// Switches to another domain's contacts (a layout of the same model): every term is
    /// recomputed by the next [`ContactElimination::update`]. Allocation-free.
    pub(crate) fn set_layout(&mut self, layout: ContactLayout) {
        self.layout = layout;
    }

    /// The dynamics workspace, for the outputs evaluated at the same state (its kinematics
    /// cache then serves both).
    pub(crate) fn data_mut(&mut self) -> &mut Data {
        &mut self.data
    }

    /// Computes every term at (q, qdot) (18 finite entries each). Allocation-free. On error the
    /// terms are partly updated and must not be used.
    pub fn update(&mut self, model: &Model, q: &[f64], qdot: &[f64]) -> Result<(), ControlError> {
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        // Slices (the model's nv checked at construction): a memcpy, not nalgebra's element loop.
        self.d.as_mut_slice().copy_from_slice(crba(model, &mut self.data, q)?.as_slice());
        self.h.as_mut_slice().copy_from_slice(nonlinear_effects(model, &mut self.data, q, qdot)?.as_slice());
        // Slices: a memset, not nalgebra's element iterator.
        self.j.as_mut_slice().fill(0.0);
        self.jdot_qdot.as_mut_slice().fill(0.0);
        // The contacts' Jdot qdot from one pass of the velocity products.
        let n = self.layout.n_contacts;
        let frames = self.layout.slots.map(|s| s.frame);
        let mut accs = [Vector6::zeros(); 3];
        frames_jdot_qdot(model, &mut self.data, q, qdot, &frames[..n], &mut accs[..n])?;
        for (k, acc) in accs.iter().enumerate().take(n) {
            let Slot { contact, frame, offset } = self.layout.slots[k];
            let rows = contact.dim();
            frame_jacobian(model, &mut self.data, q, frame, &mut jac_view(&mut self.frame_jac))?;
            for r in 0..rows {
                for c in 0..NV {
                    self.j[(offset + r, c)] = self.frame_jac[(r, c)];
                }
                self.jdot_qdot[offset + r] = acc[r];
            }
            let pose = frame_placement(model, &mut self.data, q, frame)?;
            (self.positions[k], self.orientations[k]) = (pose.translation, pose.rotation);
        }
        frame_jacobian(model, &mut self.data, q, self.layout.torso_top, &mut jac_view(&mut self.frame_jac))?;
        self.top = frame_placement(model, &mut self.data, q, self.layout.torso_top)?.translation;
        self.rotation = torso_rotation(q[3], q[4], q[5]);
        let j_top = self.frame_jac.fixed_rows::<3>(0);
        self.j_ext = self.rotation.transpose() * j_top;
        self.eliminate()
    }

    /// G0, Gx, a0, Ax from D, h, J, Jdot qdot, J_ext (module docs), through one factor
    /// D = L L^T: with W = L^-1 J^T, V = L^-1 [B, J_ext^T] and g = L^-1 h, J D^-1 J^T = W^T W,
    /// J D^-1 [B, J_ext^T] = W^T V, J D^-1 h = W^T g, then Ax = L^-T (V + W Gx) and
    /// a0 = L^-T (W G0 - g).
    fn eliminate(&mut self) -> Result<(), ControlError> {
        if !self.chol_d.factor(&self.d) {
            return Err(ControlError::NotPositiveDefinite { matrix: "D" });
        }
        // W = L^-1 J^T (the padded rows of J give zero columns).
        self.j.transpose_to(&mut self.w);
        self.chol_d.forward(&mut self.w);
        // V = L^-1 [B, J_ext^T]: the generalised forces of x.
        self.v.as_mut_slice().fill(0.0);
        for i in 0..NU {
            self.v[(NV - NU + i, i)] = 1.0;
        }
        for c in 0..3 {
            for r in 0..NV {
                self.v[(r, NU + c)] = self.j_ext[(c, r)];
            }
        }
        self.chol_d.forward(&mut self.v);
        let mut g = self.h;
        self.chol_d.forward(&mut g);
        // The products below skip the terms known to be zero (W's padded columns, the rows of
        // V's torque columns above their joint, Gx's padded rows) and compute only the lower
        // triangle of the symmetric W^T W (all `chol_m` reads); every entry is bit for bit
        // the full product's (`exact_sum`).
        let nc = self.layout.nc;
        let w = self.w.as_slice();
        let mut m = SMatrix::<f64, NC_MAX, NC_MAX>::zeros();
        for j in 0..NC_MAX {
            let wj = col(w, j, NV);
            // Rows j.. of column j: the contacts' two at a time (sharing the loads of W's
            // column j), then the padded ones.
            let mut i = j;
            while i + 1 < nc {
                (m[(i, j)], m[(i + 1, j)]) = dot2(col(w, i, NV), col(w, i + 1, NV), wj);
                i += 2;
            }
            if i < nc {
                m[(i, j)] = dot(col(w, i, NV), wj);
                i += 1;
            }
            for i in i..NC_MAX {
                m[(i, j)] = if i == j { 1.0 } else { zero_times(wj) };
            }
        }
        if !self.chol_m.factor(&m) {
            return Err(ControlError::NotPositiveDefinite { matrix: "J D^-1 J^T" });
        }
        // Gx = -(W^T V), then chi.
        let v = self.v.as_slice();
        for c in 0..NQP {
            let vc = col(v, c, NV);
            // V's torque column c is zero above its joint's row.
            let first = if c < NU { NV - NU + c } else { 0 };
            // The contacts' rows two at a time (sharing the loads of V's column), each sum
            // over the rows from `first` (a zero one summed in full), then the padded rows.
            let sum = |i: usize, s: f64| if s != 0.0 { s } else { dot(col(w, i, NV), vc) };
            let mut i = 0;
            while i + 1 < nc {
                let (s0, s1) = dot2(&col(w, i, NV)[first..], &col(w, i + 1, NV)[first..], &vc[first..]);
                (self.gx[(i, c)], self.gx[(i + 1, c)]) = (-sum(i, s0), -sum(i + 1, s1));
                i += 2;
            }
            if i < nc {
                self.gx[(i, c)] = -sum(i, dot(&col(w, i, NV)[first..], &vc[first..]));
                i += 1;
            }
            for i in i..NC_MAX {
                self.gx[(i, c)] = -zero_times(vc);
            }
        }
        self.chol_m.solve(&mut self.gx);
        for i in 0..NC_MAX {
            let s = if i >= nc { zero_times(g.as_slice()) } else { dot(col(w, i, NV), g.as_slice()) };
            self.g0[i] = s - self.jdot_qdot[i];
        }
        self.chol_m.solve(&mut self.g0);
        // Ax = V + W Gx, a0 = W G0 - g, summed down W's columns (each entry's terms in nalgebra's
        // order), its padded columns skipped.
        let gx = self.gx.as_slice();
        let mut pairs = self.ax.as_mut_slice().chunks_exact_mut(2 * NV);
        for (p, pair) in pairs.by_ref().enumerate() {
            let (ax0, ax1) = pair.split_at_mut(NV);
            w_times([col(gx, 2 * p, NC_MAX), col(gx, 2 * p + 1, NC_MAX)], w, nc, [ax0, ax1]);
        }
        w_times([col(gx, NQP - 1, NC_MAX)], w, nc, [pairs.into_remainder()]);
        for (a, &vr) in self.ax.iter_mut().zip(v) {
            *a += vr;
        }
        self.chol_d.backward(&mut self.ax);
        w_times([self.g0.as_slice()], w, nc, [self.a0.as_mut_slice()]);
        for (a, gr) in self.a0.iter_mut().zip(g.iter()) {
            *a -= gr;
        }
        self.chol_d.backward(&mut self.a0);
        Ok(())
    }

    /// Adds a joint torque `d` the plant applies besides u (a disturbance estimate,
    /// [`super::disturbance`]): h becomes h - B d, and G0, a0 move by the first [`NU`] columns
    /// of Gx, Ax times d. Call after [`ContactElimination::update`]. Allocation-free.
    pub fn add_joint_torque(&mut self, d: &[f64; NU]) {
        for (i, &di) in d.iter().enumerate() {
            if di == 0.0 {
                continue;
            }
            self.h[NV - NU + i] -= di;
            for r in 0..NC_MAX {
                self.g0[r] += self.gx[(r, i)] * di;
            }
            for r in 0..NV {
                self.a0[r] += self.ax[(r, i)] * di;
            }
        }
    }

    /// Number of contact constraints nc (15 sitting, 12 standing).
    pub fn nc(&self) -> usize {
        self.layout.nc
    }

    /// The contacts, in Gamma order.
    pub fn contacts(&self) -> impl ExactSizeIterator<Item = Contact> + '_ {
        self.layout.slots[..self.layout.n_contacts].iter().map(|s| s.contact)
    }

    /// Contact `k`'s first row in Gamma, its dimension and its frame's world position.
    pub fn contact(&self, k: usize) -> Option<(Contact, usize, Vector3<f64>)> {
        (k < self.layout.n_contacts)
            .then(|| (self.layout.slots[k].contact, self.layout.slots[k].offset, self.positions[k]))
    }

    /// Contact `k`'s frame rotation (frame axes to world): a sole's axes.
    pub fn contact_rotation(&self, k: usize) -> Option<&Matrix3<f64>> {
        self.orientations[..self.layout.n_contacts].get(k)
    }

    /// D(q) (18 x 18).
    pub fn mass_matrix(&self) -> &SMatrix<f64, NV, NV> {
        &self.d
    }

    /// h = C(q, qdot) qdot + G(q).
    pub fn nonlinear_effects(&self) -> &SVector<f64, NV> {
        &self.h
    }

    /// J (nc rows, padded with zero rows to 15).
    pub fn contact_jacobian(&self) -> &SMatrix<f64, NC_MAX, NV> {
        &self.j
    }

    /// Jdot qdot of the contacts (nc, padded with zeros).
    pub fn contact_jdot_qdot(&self) -> &SVector<f64, NC_MAX> {
        &self.jdot_qdot
    }

    /// J_ext = R^T J_top (3 x 18): the user force zeta (torso axes) acts as J_ext^T zeta.
    pub fn user_force_jacobian(&self) -> &SMatrix<f64, 3, NV> {
        &self.j_ext
    }

    /// The torso's rotation R = Rz(yaw) Ry(pitch) Rx(roll): zeta_world = R zeta.
    pub fn torso_rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// World position of `torso_top` (where zeta acts).
    pub fn torso_top_position(&self) -> &Vector3<f64> {
        &self.top
    }

    /// G0: the wrenches at x = 0 (nc, padded with zeros).
    pub fn gamma0(&self) -> &SVector<f64, NC_MAX> {
        &self.g0
    }

    /// Gx = dGamma/dx (nc x 15, padded with zero rows).
    pub fn gamma_x(&self) -> &SMatrix<f64, NC_MAX, NQP> {
        &self.gx
    }

    /// a0: the accelerations at x = 0.
    pub fn qddot0(&self) -> &SVector<f64, NV> {
        &self.a0
    }

    /// Ax = dqddot/dx (18 x 15).
    pub fn qddot_x(&self) -> &SMatrix<f64, NV, NQP> {
        &self.ax
    }

    /// Gamma(x) = G0 + Gx x.
    #[expect(clippy::op_ref, reason = "by reference: Gx is not copied for the product")]
    pub fn gamma(&self, x: &SVector<f64, NQP>) -> SVector<f64, NC_MAX> {
        self.g0 + &self.gx * x
    }

    /// qddot(x) = a0 + Ax x.
    #[expect(clippy::op_ref, reason = "by reference: Ax is not copied for the product")]
    pub fn qddot(&self, x: &SVector<f64, NQP>) -> SVector<f64, NV> {
        self.a0 + &self.ax * x
    }
}

/// `out[i] = W x[i]` for the 18 x 15 column-major `w` whose columns from `nc` on are zero,
/// `K` products at a time (sharing the loads of W): each entry summed over W's columns in
/// order (nalgebra's order), those columns skipped, and summed in full where that gives zero
/// (`exact_sum`).
fn w_times<const K: usize>(x: [&[f64]; K], w: &[f64], nc: usize, mut out: [&mut [f64]; K]) {
    for (o, x) in out.iter_mut().zip(&x) {
        for (o, &wr) in o.iter_mut().zip(col(w, 0, NV)) {
            *o = wr * x[0];
        }
    }
    for k in 1..nc {
        let wk = col(w, k, NV);
        match (out.as_mut_slice(), x.as_slice()) {
            ([o0, o1], [x0, x1]) => {
                let (a, b) = (x0[k], x1[k]);
                for ((o0, o1), &wr) in o0.iter_mut().zip(o1.iter_mut()).zip(wk) {
                    *o0 += wr * a;
                    *o1 += wr * b;
                }
            }
            _ => {
                for (o, x) in out.iter_mut().zip(&x) {
                    let xk = x[k];
                    for (o, &wr) in o.iter_mut().zip(wk) {
                        *o += wr * xk;
                    }
                }
            }
        }
    }
    for (o, x) in out.iter_mut().zip(&x) {
        for (r, o) in o.iter_mut().enumerate() {
            if *o == 0.0 {
                *o = full_dot(NC_MAX, |k| w[k * NV + r], |k| x[k]);
            }
        }
    }
}

/// Column `c` of a column-major matrix of `len` rows stored as `m`.
fn col(m: &[f64], c: usize, len: usize) -> &[f64] {
    &m[c * len..(c + 1) * len]
}

/// A dynamic view of a 6 x 18 stack matrix, for exo-dynamics' Jacobian writers.
fn jac_view(m: &mut SMatrix<f64, 6, NV>) -> DMatrixViewMut<'_, f64> {
    DMatrixViewMut::from_slice(m.as_mut_slice(), 6, NV)
}

/// R = Rz(yaw) Ry(pitch) Rx(roll) (the base's ZYX Euler angles, q[3..6]).
pub(crate) fn torso_rotation(yaw: f64, pitch: f64, roll: f64) -> Matrix3<f64> {
    let (sy, cy) = sin_cos(yaw);
    let (sp, cp) = sin_cos(pitch);
    let (sr, cr) = sin_cos(roll);
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// `(sin x, cos x)`: the platform's `sin_cos` with std (the host's bits, unchanged), libm's
/// without.
fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        (libm::sin(x), libm::cos(x))
    }
}
