//! One stage's QP: its wrench rows, reference and bounds, and the values of the QP of the
//! module docs it writes each tick into the shared [`Workspace`], in its pattern's order, in
//! full over x and reduced over z ([`Reduction`]), plus the soft-equality fallback's.

use exo_dynamics::Model;
use nalgebra::SMatrix;

use super::super::contact_rows::{HalfPlanes, RowsSpec, MAX_WRENCH_ROWS};
use super::super::disturbance::{DisturbanceObserver, ForceReadings};
use super::super::elimination::{ContactLayout, NQP, NU};
use super::super::error::ControlError;
use super::super::reduction::Reduction;
use super::super::sole::SoleRectangle;
use super::command::Law;
use super::reference::{Reference, SP_INTEGRAL_OUTPUT};
use super::settings::DomainSettings;
use super::workspace::{Lengths, Workspace};
use crate::contact::Contact;
use crate::outputs::{TrackingGains, MAX_OUTPUTS};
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

/// One stage's QP: its contacts, wrench rows, reference, weights and bounds, and the
/// reduction of its equality rows; its values are written into the shared [`Workspace`].
#[derive(Debug, Clone)]
pub(super) struct Assembly {
    pub layout: ContactLayout,
    /// Its wrench rows, rebuilt in the workspace when it starts.
    pub rows: RowsSpec,
    pub reference: Reference,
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
    /// The lengths of its values in the workspace's buffers.
    pub len: Lengths,
    /// The law's QP with its equality rows eliminated, as solved.
    pub reduction: Reduction,
}

/// The pattern over x: P diagonal (dense upper triangle with `dense_p`); A_eq dense (ny x 15);
/// A_in: `m_dense` dense rows (wrench rows, then the SP joint rows), then the torque bounds (one
/// entry each), then the user-force rows (over zeta's 3 columns). Values row-major. The law's
/// QP is solved in its reduction ([`Reduction`]).
fn pattern(ny: usize, m_dense: usize, dense_p: bool) -> QpPattern {
    let mut p = QpPattern::new(0, 0, 0);
    fill_pattern(&mut p, ny, m_dense, dense_p);
    p
}

/// Writes [`pattern`] into `out`, reusing its storage (allocation-free within its capacity).
fn fill_pattern(out: &mut QpPattern, ny: usize, m_dense: usize, dense_p: bool) {
    let dense = |rows: usize| (0..rows).flat_map(|r| (0..NQP).map(move |c| (r, c)));
    let torque = (0..TORQUE_ROWS).map(move |r| (m_dense + r, r / 2));
    let zeta = (0..ZETA_ROWS).flat_map(move |r| (0..3).map(move |c| (m_dense + TORQUE_ROWS + r, NU + c)));
    (out.n, out.m_eq, out.m_in) = (NQP, ny, m_dense + TORQUE_ROWS + ZETA_ROWS);
    out.p.clear();
    if dense_p {
        out.p.extend((0..NQP).flat_map(|r| (r..NQP).map(move |c| (r, c))));
    } else {
        out.p.extend((0..NQP).map(|i| (i, i)));
    }
    out.a_eq.clear();
    out.a_eq.extend(dense(ny));
    out.a_in.clear();
    out.a_in.extend(dense(m_dense).chain(torque).chain(zeta));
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
    /// The stage of `setup`, regulating to `reference`, built on `ws` (the workspace of the
    /// setup's model, grown to the stage's lengths): its values at the set-up state (left in
    /// `ws`), and (not with [`DomainSettings::soft_outputs`]) the reduction of its equality rows
    /// chosen there.
    pub fn new(setup: &Setup<'_>, reference: Reference, ws: &mut Workspace) -> Result<Self, ControlError> {
        let Setup { law, model, contacts, polygon, plan, settings, start: (t0, q0, qdot0) } = *setup;
        settings.validate()?;
        let weight = plan.user_mass_kg * model.gravity().norm();
        if !(weight.is_finite() && weight > 0.0) {
            return Err(ControlError::BadSetting { field: "user.mass_kg" });
        }
        let layout = ContactLayout::new(model, contacts)?;
        let f = &plan.friction;
        let sole =
            |foot| SoleRectangle::from_model(model, foot)?.shrunk(settings.foot_cop_margin_m, "foot_cop_margin_m");
        let soles = [sole(Contact::RightFoot)?, sole(Contact::LeftFoot)?];
        let share = settings.cone_share;
        let rows = RowsSpec::new(
            share * f.mu_feet,
            share * f.mu_chair,
            share * f.gamma_feet_m,
            soles,
            HalfPlanes::from_polygon(polygon)?,
            !settings.contact_constraints,
        )?;
        ws.activate(layout, &rows);
        let ny = reference.ny();
        settings.gains.validate(ny)?;
        let m_dense = ws.rows.len() + if law == Law::Sp { JOINT_ROWS } else { 0 };
        let m_in = m_dense + TORQUE_ROWS + ZETA_ROWS;
        let full = pattern(ny, m_dense, false);
        let len = Lengths {
            p: NQP,
            a_eq: full.nnz_a_eq(),
            b_eq: ny,
            a_in: full.nnz_a_in(),
            b_in: m_in,
            p_soft: NQP * (NQP + 1) / 2,
            a_full: m_in * NQP,
            ..Lengths::default()
        };
        ws.fit(&len);
        let mut asm = Assembly {
            layout,
            rows,
            reference,
            gains: settings.gains,
            alpha: settings.alpha,
            torque_max: settings.torque_max_nm,
            weight,
            lateral: settings.zeta_lateral_max_n,
            soft_weight: settings.soft_equality_weight,
            cost_scale: settings.cost_scale,
            ny,
            m_dense,
            len,
            // Replaced below, once A_eq at the set-up state is known.
            reduction: Reduction::placeholder(),
        };
        asm.assemble(ws, t0, q0, qdot0, None, None, false, None)?;
        asm.fill_soft(ws);
        ws.pattern.reserve_for(&asm.soft_pattern());
        if !settings.soft_outputs {
            asm.reduction = Reduction::new(&full, &ws.a_eq[..len.a_eq], &asm.torque_max).ok_or(NO_BASIS)?;
            let reduced = asm.reduction.pattern();
            (asm.len.p_z, asm.len.q_z, asm.len.a_z) = (reduced.nnz_p(), reduced.n(), reduced.nnz_a_in());
            ws.fit(&asm.len);
            ws.pattern.reserve_for(&reduced);
            if !asm.reduce(ws) {
                return Err(NO_BASIS);
            }
        }
        asm.reduction.fill_pattern(&mut ws.pattern);
        Ok(asm)
    }

    /// The soft-equality QP's pattern (allocates: for the set-up).
    pub fn soft_pattern(&self) -> QpPattern {
        pattern_soft(self.m_dense)
    }

    /// Writes the soft-equality QP's pattern into `out` (allocation-free within its capacity).
    pub fn fill_soft_pattern(&self, out: &mut QpPattern) {
        fill_pattern(out, 0, self.m_dense, true);
    }

    pub fn reduced_data<'w>(&self, ws: &'w Workspace) -> QpData<'w> {
        let n = &self.len;
        QpData {
            p: &ws.p_z[..n.p_z],
            q: &ws.q_z[..n.q_z],
            a_eq: &[],
            b_eq: &[],
            a_in: &ws.a_z[..n.a_z],
            b_in: &ws.b_z[..n.b_in],
        }
    }

    /// The reduced QP's values from the full ones; false when the basic block of A_eq is
    /// singular at this state.
    pub fn reduce(&mut self, ws: &mut Workspace) -> bool {
        let (r, n) = (&mut self.reduction, &self.len);
        if !r.factor(&ws.a_eq[..n.a_eq], &ws.b_eq[..n.b_eq]) {
            return false;
        }
        r.cost(&ws.p[..n.p], &ws.q[..n.p], &mut ws.p_z[..n.p_z], &mut ws.q_z[..n.q_z]);
        r.rows(
            &ws.a_in[..n.a_in],
            &ws.b_in[..n.b_in],
            &mut ws.a_full[..n.a_full],
            &mut ws.a_z[..n.a_z],
            &mut ws.b_z[..n.b_in],
        );
        true
    }

    pub fn soft_data<'w>(&self, ws: &'w Workspace) -> QpData<'w> {
        let n = &self.len;
        QpData {
            p: &ws.p_soft[..n.p_soft],
            q: &ws.q_soft[..n.p],
            a_eq: &[],
            b_eq: &[],
            a_in: &ws.a_in[..n.a_in],
            b_in: &ws.b_in[..n.b_in],
        }
    }

    /// The cost 1/2 x' P x + q' x = k/2 (|u - u_ref|^2 + alpha |zeta - zeta_ref|^2) + const
    /// (k the cost scale) with the reference `reference` (the law's when `None`).
    pub fn set_cost_reference(&self, ws: &mut Workspace, reference: Option<([f64; NU], [f64; 3])>) {
        let (u_ref, zeta_ref) = reference.unwrap_or(ws.law_reference);
        let k = self.cost_scale;
        for (i, u) in u_ref.into_iter().enumerate() {
            ws.p[i] = k;
            ws.q[i] = -k * u;
        }
        for (i, z) in zeta_ref.into_iter().enumerate() {
            ws.p[NU + i] = k * self.alpha;
            ws.q[NU + i] = -k * self.alpha * z;
        }
    }

    /// Every value of the QP at (t, q, qdot) (inputs checked by the caller) into `ws`.
    /// `advance`: this is a tick (the SP integral moves on); `false` only for the set-up. With
    /// `observed`, the observer's estimate at this state (updated on the readings, held without
    /// them) enters the dynamics
    /// ([`super::super::disturbance`]).
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(
        &mut self,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        command: Option<&[f64]>,
        reference: Option<([f64; NU], [f64; 3])>,
        advance: bool,
        observed: Option<(&mut DisturbanceObserver, Option<&ForceReadings<'_>>)>,
    ) -> Result<(), ControlError> {
        ws.elim.update(&ws.model, q, qdot)?;
        if let Some((observer, readings)) = observed {
            let d = match readings {
                Some(r) => *observer.update(&ws.elim, r),
                None => *observer.estimate(),
            };
            ws.elim.add_joint_torque(&d);
        }
        ws.rows.update(&ws.elim);
        let Workspace { model, elim, terms, desired, tracking, .. } = ws;
        self.reference.evaluate(model, elim.data_mut(), t, q, qdot, terms, desired)?;
        tracking.update(terms, desired, &self.gains)?;
        let ny = self.ny;
        match command {
            Some(c) => ws.y_cmd[..ny].copy_from_slice(c),
            None => ws.y_cmd[..ny].copy_from_slice(ws.tracking.command()),
        }
        if command.is_none() {
            if let Some(k) = self.reference.knee_integral(ws.tracking.y(), t, advance) {
                ws.y_cmd[SP_INTEGRAL_OUTPUT] -= k;
            }
        }
        ws.law_reference = self.reference.feedforward(t);
        self.set_cost_reference(ws, reference);

        // Equality rows: J_h Ax x = Y - Jdot_h qdot - J_h a0.
        let jh = ws.terms.jacobian_padded();
        let a_eq: SMatrix<f64, MAX_OUTPUTS, NQP> = jh * ws.elim.qddot_x();
        let jh_a0 = jh * ws.elim.qddot0();
        for r in 0..ny {
            for c in 0..NQP {
                ws.a_eq[r * NQP + c] = a_eq[(r, c)];
            }
            ws.b_eq[r] = ws.y_cmd[r] - ws.terms.jdot_qdot()[r] - jh_a0[r];
        }

        // Wrench rows: (S Gx + [0, W R]) x <= -S G0.
        let s = ws.rows.gamma_coefficients();
        let rot = ws.elim.torso_rotation();
        let a_wr: SMatrix<f64, MAX_WRENCH_ROWS, NQP> = s * ws.elim.gamma_x();
        let w_r: SMatrix<f64, MAX_WRENCH_ROWS, 3> = ws.rows.zeta_coefficients() * rot;
        let b_wr = -(s * ws.elim.gamma0());
        let m_wr = ws.rows.len();
        for r in 0..m_wr {
            for c in 0..NQP {
                let zeta_part = if c >= NU { w_r[(r, c - NU)] } else { 0.0 };
                ws.a_in[r * NQP + c] = a_wr[(r, c)] + zeta_part;
            }
            ws.b_in[r] = b_wr[r];
        }

        // SP joint rows, scaled by 2 / dt^2: +-(Ax_j x) <= +-(2 (bound - q - dt qdot) / dt^2 - a0_j).
        if let Some(bounds) = self.reference.joint_bounds() {
            let dt = bounds.dt;
            let k = 2.0 / (dt * dt);
            let (ax, a0) = (ws.elim.qddot_x(), ws.elim.qddot0());
            for j in 0..NU {
                let v = 6 + j;
                let reach = q[v] + dt * qdot[v];
                let (hi_row, lo_row) = (m_wr + 2 * j, m_wr + 2 * j + 1);
                for c in 0..NQP {
                    ws.a_in[hi_row * NQP + c] = ax[(v, c)];
                    ws.a_in[lo_row * NQP + c] = -ax[(v, c)];
                }
                ws.b_in[hi_row] = k * (bounds.upper[j] - reach) - a0[v];
                ws.b_in[lo_row] = a0[v] - k * (bounds.lower[j] - reach);
            }
        }

        // Torque bounds.
        let m_dense = self.m_dense;
        let base = m_dense * NQP;
        for i in 0..NU {
            ws.a_in[base + 2 * i] = 1.0;
            ws.a_in[base + 2 * i + 1] = -1.0;
            ws.b_in[m_dense + 2 * i] = self.torque_max[i];
            ws.b_in[m_dense + 2 * i + 1] = self.torque_max[i];
        }

        // User force, world axes: zeta_world_i = R.row(i) zeta.
        let rot = *ws.elim.torso_rotation();
        let base = base + TORQUE_ROWS;
        let row0 = m_dense + TORQUE_ROWS;
        let bounds = [(0, self.weight, 0.0), (1, self.lateral, self.lateral), (2, self.weight, 0.0)];
        for (k, (axis, upper, lower)) in bounds.into_iter().enumerate() {
            for c in 0..3 {
                ws.a_in[base + (2 * k) * 3 + c] = rot[(axis, c)];
                ws.a_in[base + (2 * k + 1) * 3 + c] = -rot[(axis, c)];
            }
            ws.b_in[row0 + 2 * k] = upper;
            ws.b_in[row0 + 2 * k + 1] = lower;
        }
        Ok(())
    }

    /// The soft-equality QP's cost (filled only when the fallback needs it): P + k w A_eq' A_eq
    /// (k the cost scale; upper triangle, row by row as `with_p_dense` orders it) and
    /// q - k w A_eq' b_eq.
    pub fn fill_soft(&self, ws: &mut Workspace) {
        let (ny, w) = (self.ny, self.cost_scale * self.soft_weight);
        let mut k = 0;
        for r in 0..NQP {
            for c in r..NQP {
                let mut v = if r == c { ws.p[c] } else { 0.0 };
                for e in 0..ny {
                    v += w * ws.a_eq[e * NQP + r] * ws.a_eq[e * NQP + c];
                }
                if let Some(slot) = ws.p_soft.get_mut(k) {
                    *slot = v;
                }
                k += 1;
            }
        }
        for c in 0..NQP {
            let mut v = ws.q[c];
            for e in 0..ny {
                v -= w * ws.a_eq[e * NQP + c] * ws.b_eq[e];
            }
            ws.q_soft[c] = v;
        }
    }
}
