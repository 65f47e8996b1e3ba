//! A domain controller's QP values: the per-tick terms (elimination, wrench rows, outputs,
//! tracking) and the QP of the module docs in its pattern's order, in full over x and reduced
//! over z ([`Reduction`]), plus the soft-equality fallback's.

use alloc::vec;
use alloc::vec::Vec;

use exo_dynamics::Model;
use nalgebra::SMatrix;

use super::super::contact_rows::{ContactRows, HalfPlanes, MAX_WRENCH_ROWS};
use super::super::disturbance::{DisturbanceObserver, ForceReadings};
use super::super::elimination::{ContactElimination, NQP, NU};
use super::super::error::ControlError;
use super::super::reduction::Reduction;
use super::super::sole::SoleRectangle;
use super::command::Law;
use super::reference::{Reference, SP_INTEGRAL_OUTPUT};
use super::settings::DomainSettings;
use crate::contact::Contact;
use crate::outputs::{DesiredOutputs, OutputTerms, TrackingError, TrackingGains, MAX_OUTPUTS};
use crate::plan::Plan;
use crate::qp::{QpData, QpPattern};

/// Torque-bound rows (two a joint).
const TORQUE_ROWS: usize = 2 * NU;
/// User-force rows (two a world axis).
const ZETA_ROWS: usize = 6;
/// SP joint-bound rows (two a joint).
const JOINT_ROWS: usize = 2 * NU;

/// No ny torque columns of A_eq are independent at the set-up state.
const NO_BASIS: ControlError = ControlError::BadSetting { field: "outputs: no ny independent torque columns in A_eq" };

/// Everything but the solvers: the per-tick terms and the QP's values in its pattern's order.
#[derive(Debug, Clone)]
pub(super) struct Assembly {
    pub model: Model,
    pub elim: ContactElimination,
    pub rows: ContactRows,
    pub reference: Reference,
    pub terms: OutputTerms,
    pub desired: DesiredOutputs,
    pub tracking: TrackingError,
    pub gains: TrackingGains,
    pub alpha: f64,
    pub torque_max: [f64; NU],
    pub weight: f64,
    pub lateral: f64,
    pub soft_weight: f64,
    pub cost_scale: f64,
    pub ny: usize,
    /// Dense inequality rows: the wrench rows, then (SP) the joint rows.
    pub m_dense: usize,
    /// The Y imposed at the last assembly (ny, padded).
    pub y_cmd: [f64; MAX_OUTPUTS],
    /// The law's cost reference (u*, zeta*; zeros for SP) at the last assembly.
    pub law_reference: ([f64; NU], [f64; 3]),
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub a_eq: Vec<f64>,
    pub b_eq: Vec<f64>,
    pub a_in: Vec<f64>,
    pub b_in: Vec<f64>,
    /// The soft-equality QP's P (dense upper triangle, row by row) and q.
    pub p_soft: Vec<f64>,
    pub q_soft: Vec<f64>,
    /// The law's QP with its equality rows eliminated, as solved, and its values.
    pub reduction: Reduction,
    pub p_z: Vec<f64>,
    pub q_z: Vec<f64>,
    pub a_z: Vec<f64>,
    pub b_z: Vec<f64>,
}

/// The pattern over x: P diagonal (dense upper triangle with `dense_p`); A_eq dense (ny x 15);
/// A_in: `m_dense` dense rows (wrench rows, then the SP joint rows), then the torque bounds (one
/// entry each), then the user-force rows (over zeta's 3 columns). Values row-major. The law's
/// QP is solved in its reduction ([`Reduction`]).
fn pattern(ny: usize, m_dense: usize, dense_p: bool) -> QpPattern {
    let torque = (0..TORQUE_ROWS).map(move |r| (m_dense + r, r / 2));
    let zeta = (0..ZETA_ROWS).flat_map(move |r| (0..3).map(move |c| (m_dense + TORQUE_ROWS + r, NU + c)));
    let a_in: Vec<(usize, usize)> =
        QpPattern::dense_entries(m_dense, NQP).into_iter().chain(torque).chain(zeta).collect();
    let p = QpPattern::new(NQP, ny, m_dense + TORQUE_ROWS + ZETA_ROWS);
    let p = if dense_p { p.with_p_dense() } else { p.with_p_diagonal() };
    p.with_a_eq(QpPattern::dense_entries(ny, NQP)).with_a_in(a_in)
}

/// The soft-equality fallback's pattern: no equality rows, P dense.
fn pattern_soft(m_dense: usize) -> QpPattern {
    pattern(0, m_dense, true)
}

/// What a domain controller is built from besides its reference.
#[derive(Clone, Copy)]
pub(super) struct Setup<'a> {
    /// SU or SP.
    pub law: Law,
    /// The controller's model (the 18-coordinate exo; cloned).
    pub model: &'a Model,
    /// The domain's contacts.
    pub contacts: &'a [Contact],
    /// The polygon the ZMP is kept in.
    pub polygon: &'a [[f64; 2]],
    /// The plan's user mass and friction.
    pub plan: &'a Plan,
    /// The settings.
    pub settings: &'a DomainSettings,
    /// The state the QP is set up at: t, q, qdot.
    pub start: (f64, &'a [f64], &'a [f64]),
}

impl Assembly {
    /// The assembly of `setup`, regulating to `reference`: its values at the set-up state,
    /// and (not with [`DomainSettings::soft_outputs`]) the reduction of its equality rows
    /// chosen there.
    pub fn new(setup: &Setup<'_>, reference: Reference) -> Result<Self, ControlError> {
        let Setup { law, model, contacts, polygon, plan, settings, start: (t0, q0, qdot0) } = *setup;
        settings.validate()?;
        let weight = plan.user_mass_kg * model.gravity().norm();
        if !(weight.is_finite() && weight > 0.0) {
            return Err(ControlError::BadSetting { field: "user.mass_kg" });
        }
        let elim = ContactElimination::new(model, contacts)?;
        let f = &plan.friction;
        let sole =
            |foot| SoleRectangle::from_model(model, foot)?.shrunk(settings.foot_cop_margin_m, "foot_cop_margin_m");
        let soles = [sole(Contact::RightFoot)?, sole(Contact::LeftFoot)?];
        let share = settings.cone_share;
        let mut rows = ContactRows::new(
            &elim,
            share * f.mu_feet,
            share * f.mu_chair,
            share * f.gamma_feet_m,
            soles,
            HalfPlanes::from_polygon(polygon)?,
        )?;
        if !settings.contact_constraints {
            rows.clear();
        }
        let ny = reference.ny();
        settings.gains.validate(ny)?;
        let m_dense = rows.len() + if law == Law::Sp { JOINT_ROWS } else { 0 };
        let m_in = m_dense + TORQUE_ROWS + ZETA_ROWS;
        let full = pattern(ny, m_dense, false);
        let soft_pattern = pattern_soft(m_dense);
        let mut asm = Assembly {
            model: model.clone(),
            elim,
            rows,
            reference,
            terms: OutputTerms::new(),
            desired: DesiredOutputs::new(),
            tracking: TrackingError::new(),
            gains: settings.gains,
            alpha: settings.alpha,
            torque_max: settings.torque_max_nm,
            weight,
            lateral: settings.zeta_lateral_max_n,
            soft_weight: settings.soft_equality_weight,
            cost_scale: settings.cost_scale,
            ny,
            m_dense,
            y_cmd: [0.0; MAX_OUTPUTS],
            law_reference: ([0.0; NU], [0.0; 3]),
            p: vec![0.0; NQP],
            q: vec![0.0; NQP],
            a_eq: vec![0.0; full.nnz_a_eq()],
            b_eq: vec![0.0; ny],
            a_in: vec![0.0; full.nnz_a_in()],
            b_in: vec![0.0; m_in],
            p_soft: vec![0.0; soft_pattern.nnz_p()],
            q_soft: vec![0.0; NQP],
            // Replaced below, once A_eq at the set-up state is known.
            reduction: Reduction::placeholder(),
            p_z: Vec::new(),
            q_z: Vec::new(),
            a_z: Vec::new(),
            b_z: Vec::new(),
        };
        asm.assemble(t0, q0, qdot0, None, None, false, None)?;
        asm.fill_soft();
        if !settings.soft_outputs {
            asm.reduction = Reduction::new(&full, &asm.a_eq, &asm.torque_max).ok_or(NO_BASIS)?;
            let reduced = asm.reduction.pattern();
            asm.p_z = vec![0.0; reduced.nnz_p()];
            asm.q_z = vec![0.0; reduced.n()];
            asm.a_z = vec![0.0; reduced.nnz_a_in()];
            asm.b_z = vec![0.0; reduced.m_in()];
            if !asm.reduce() {
                return Err(NO_BASIS);
            }
        }
        Ok(asm)
    }

    /// The soft-equality QP's pattern (allocates: for the set-up).
    pub fn soft_pattern(&self) -> QpPattern {
        pattern_soft(self.m_dense)
    }

    pub fn reduced_data(&self) -> QpData<'_> {
        QpData { p: &self.p_z, q: &self.q_z, a_eq: &[], b_eq: &[], a_in: &self.a_z, b_in: &self.b_z }
    }

    /// The reduced QP's values from the full ones; false when the basic block of A_eq is
    /// singular at this state.
    pub fn reduce(&mut self) -> bool {
        let r = &mut self.reduction;
        if !r.factor(&self.a_eq, &self.b_eq) {
            return false;
        }
        r.cost(&self.p, &self.q, &mut self.p_z, &mut self.q_z);
        r.rows(&self.a_in, &self.b_in, &mut self.a_z, &mut self.b_z);
        true
    }

    pub fn soft_data(&self) -> QpData<'_> {
        QpData { p: &self.p_soft, q: &self.q_soft, a_eq: &[], b_eq: &[], a_in: &self.a_in, b_in: &self.b_in }
    }

    /// The cost 1/2 x' P x + q' x = k/2 (|u - u_ref|^2 + alpha |zeta - zeta_ref|^2) + const
    /// (k the cost scale) with the reference `reference` (the law's when `None`).
    pub fn set_cost_reference(&mut self, reference: Option<([f64; NU], [f64; 3])>) {
        let (u_ref, zeta_ref) = reference.unwrap_or(self.law_reference);
        let k = self.cost_scale;
        for (i, u) in u_ref.into_iter().enumerate() {
            self.p[i] = k;
            self.q[i] = -k * u;
        }
        for (i, z) in zeta_ref.into_iter().enumerate() {
            self.p[NU + i] = k * self.alpha;
            self.q[NU + i] = -k * self.alpha * z;
        }
    }

    /// Every value of the QP at (t, q, qdot) (inputs checked by the caller). `advance`: this is
    /// a tick (the SP integral moves on); `false` only for the set-up. With `observed`, the
    /// observer's estimate at this state enters the dynamics ([`super::super::disturbance`]).
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        command: Option<&[f64]>,
        reference: Option<([f64; NU], [f64; 3])>,
        advance: bool,
        observed: Option<(&mut DisturbanceObserver, &ForceReadings<'_>)>,
    ) -> Result<(), ControlError> {
        self.elim.update(&self.model, q, qdot)?;
        if let Some((observer, readings)) = observed {
            let d = *observer.update(&self.elim, readings);
            self.elim.add_joint_torque(&d);
        }
        self.rows.update(&self.elim);
        self.reference.evaluate(&self.model, t, q, qdot, &mut self.terms, &mut self.desired)?;
        self.tracking.update(&self.terms, &self.desired, &self.gains)?;
        let ny = self.ny;
        match command {
            Some(c) => self.y_cmd[..ny].copy_from_slice(c),
            None => self.y_cmd[..ny].copy_from_slice(self.tracking.command()),
        }
        if command.is_none() {
            if let Some(k) = self.reference.knee_integral(self.tracking.y(), t, advance) {
                self.y_cmd[SP_INTEGRAL_OUTPUT] -= k;
            }
        }
        self.law_reference = self.reference.feedforward(t);
        self.set_cost_reference(reference);

        // Equality rows: J_h Ax x = Y - Jdot_h qdot - J_h a0.
        let jh = self.terms.jacobian_padded();
        let a_eq: SMatrix<f64, MAX_OUTPUTS, NQP> = jh * self.elim.qddot_x();
        let jh_a0 = jh * self.elim.qddot0();
        for r in 0..ny {
            for c in 0..NQP {
                self.a_eq[r * NQP + c] = a_eq[(r, c)];
            }
            self.b_eq[r] = self.y_cmd[r] - self.terms.jdot_qdot()[r] - jh_a0[r];
        }

        // Wrench rows: (S Gx + [0, W R]) x <= -S G0.
        let s = self.rows.gamma_coefficients();
        let rot = self.elim.torso_rotation();
        let a_wr: SMatrix<f64, MAX_WRENCH_ROWS, NQP> = s * self.elim.gamma_x();
        let w_r: SMatrix<f64, MAX_WRENCH_ROWS, 3> = self.rows.zeta_coefficients() * rot;
        let b_wr = -(s * self.elim.gamma0());
        let m_wr = self.rows.len();
        for r in 0..m_wr {
            for c in 0..NQP {
                let zeta_part = if c >= NU { w_r[(r, c - NU)] } else { 0.0 };
                self.a_in[r * NQP + c] = a_wr[(r, c)] + zeta_part;
            }
            self.b_in[r] = b_wr[r];
        }

        // SP joint rows, scaled by 2 / dt^2: +-(Ax_j x) <= +-(2 (bound - q - dt qdot) / dt^2 - a0_j).
        if let Some(bounds) = self.reference.joint_bounds() {
            let dt = bounds.dt;
            let k = 2.0 / (dt * dt);
            let (ax, a0) = (self.elim.qddot_x(), self.elim.qddot0());
            for j in 0..NU {
                let v = 6 + j;
                let reach = q[v] + dt * qdot[v];
                let (hi_row, lo_row) = (m_wr + 2 * j, m_wr + 2 * j + 1);
                for c in 0..NQP {
                    self.a_in[hi_row * NQP + c] = ax[(v, c)];
                    self.a_in[lo_row * NQP + c] = -ax[(v, c)];
                }
                self.b_in[hi_row] = k * (bounds.upper[j] - reach) - a0[v];
                self.b_in[lo_row] = a0[v] - k * (bounds.lower[j] - reach);
            }
        }

        // Torque bounds.
        let m_dense = self.m_dense;
        let base = m_dense * NQP;
        for i in 0..NU {
            self.a_in[base + 2 * i] = 1.0;
            self.a_in[base + 2 * i + 1] = -1.0;
            self.b_in[m_dense + 2 * i] = self.torque_max[i];
            self.b_in[m_dense + 2 * i + 1] = self.torque_max[i];
        }

        // User force, world axes: zeta_world_i = R.row(i) zeta.
        let base = base + TORQUE_ROWS;
        let row0 = m_dense + TORQUE_ROWS;
        let bounds = [(0, self.weight, 0.0), (1, self.lateral, self.lateral), (2, self.weight, 0.0)];
        for (k, (axis, upper, lower)) in bounds.into_iter().enumerate() {
            for c in 0..3 {
                self.a_in[base + (2 * k) * 3 + c] = rot[(axis, c)];
                self.a_in[base + (2 * k + 1) * 3 + c] = -rot[(axis, c)];
            }
            self.b_in[row0 + 2 * k] = upper;
            self.b_in[row0 + 2 * k + 1] = lower;
        }
        Ok(())
    }

    /// The soft-equality QP's cost (filled only when the fallback needs it): P + k w A_eq' A_eq
    /// (k the cost scale; upper triangle, row by row as `with_p_dense` orders it) and
    /// q - k w A_eq' b_eq.
    pub fn fill_soft(&mut self) {
        let (ny, w) = (self.ny, self.cost_scale * self.soft_weight);
        let mut k = 0;
        for r in 0..NQP {
            for c in r..NQP {
                let mut v = if r == c { self.p[c] } else { 0.0 };
                for e in 0..ny {
                    v += w * self.a_eq[e * NQP + r] * self.a_eq[e * NQP + c];
                }
                if let Some(slot) = self.p_soft.get_mut(k) {
                    *slot = v;
                }
                k += 1;
            }
        }
        for c in 0..NQP {
            let mut v = self.q[c];
            for e in 0..ny {
                v -= w * self.a_eq[e * NQP + c] * self.b_eq[e];
            }
            self.q_soft[c] = v;
        }
    }
}
