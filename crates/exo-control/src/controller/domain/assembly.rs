//! One stage's QP: its wrench rows, reference and bounds, and the values of the QP of the
//! module docs it writes each tick into the shared [`Workspace`], in its pattern's order, in
//! full over x and reduced over z ([`Reduction`]), plus the soft-equality fallback's.

use exo_dynamics::Model;

use super::super::contact_rows::{HalfPlanes, RowsSpec};
use super::super::disturbance::{DisturbanceObserver, ForceReadings};
use super::super::elimination::{ContactLayout, NC_MAX, NQP, NU, NV};
use super::super::error::ControlError;
use super::super::exact_sum::{full_dot, Terms};
use super::super::reduction::Reduction;
use super::super::sole::SoleRectangle;
use super::command::Law;
use super::reference::{Reference, SP_INTEGRAL_OUTPUT};
use super::settings::DomainSettings;
use super::workspace::{Lengths, Workspace};
use crate::contact::Contact;
use crate::outputs::TrackingGains;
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

/// The numbers of A_eq's and A_in's entries in [`pattern`] (what [`fill_pattern`] writes),
/// without building it.
fn pattern_nnz(ny: usize, m_dense: usize) -> (usize, usize) {
    (ny * NQP, m_dense * NQP + TORQUE_ROWS + ZETA_ROWS * 3)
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
    pub plan: &'a Plan<'a>,
    /// The settings.
    pub settings: &'a DomainSettings,
    /// The state the QP is set up at: t, q, qdot.
    pub start: (f64, &'a [f64], &'a [f64]),
}

impl Assembly {
    /// The stage of `setup`, regulating to `reference`, on `ws` (the workspace of the setup's
    /// model, laid out for the stage and grown to its lengths); [`Assembly::set_up`] completes
    /// it. Two steps so that the caller can box it in between: the value (kB) is then not on the
    /// stack while the set-up's assembly runs below it.
    pub fn new(setup: &Setup<'_>, reference: Reference, ws: &mut Workspace) -> Result<Self, ControlError> {
        let Setup { law, model, contacts, polygon, plan, settings, .. } = *setup;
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
        ws.activate(layout, &rows, None);
        let ny = reference.ny();
        settings.gains.validate(ny)?;
        let m_dense = ws.rows.len() + if law == Law::Sp { JOINT_ROWS } else { 0 };
        let m_in = m_dense + TORQUE_ROWS + ZETA_ROWS;
        let (nnz_a_eq, nnz_a_in) = pattern_nnz(ny, m_dense);
        let len = Lengths {
            p: NQP,
            a_eq: nnz_a_eq,
            b_eq: ny,
            a_in: nnz_a_in,
            b_in: m_in,
            p_soft: NQP * (NQP + 1) / 2,
            a_full: m_in * NQP,
            ..Lengths::default()
        };
        ws.fit(&len);
        Ok(Assembly {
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
            // Replaced by `set_up`, once A_eq at the set-up state is known.
            reduction: Reduction::placeholder(),
        })
    }

    /// Completes [`Assembly::new`] on the same `setup` and `ws`: its values at the set-up state
    /// (left in `ws`), and (not with [`DomainSettings::soft_outputs`]) the reduction of its
    /// equality rows chosen there.
    pub fn set_up(&mut self, setup: &Setup<'_>, ws: &mut Workspace) -> Result<(), ControlError> {
        let (t0, q0, qdot0) = setup.start;
        self.assemble(ws, t0, q0, qdot0, None, None, false, None)?;
        self.fill_soft(ws);
        ws.pattern.reserve_for(&self.soft_pattern());
        if !setup.settings.soft_outputs {
            let full = pattern(self.ny, self.m_dense, false);
            self.reduction = Reduction::new(&full, &ws.a_eq[..self.len.a_eq], &self.torque_max).ok_or(NO_BASIS)?;
            let reduced = self.reduction.pattern();
            (self.len.p_z, self.len.q_z, self.len.a_z) = (reduced.nnz_p(), reduced.n(), reduced.nnz_a_in());
            ws.fit(&self.len);
            ws.pattern.reserve_for(&reduced);
            if !self.reduce(ws) {
                return Err(NO_BASIS);
            }
        }
        self.reduction.fill_pattern(&mut ws.pattern);
        Ok(())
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

        // Equality rows: J_h Ax x = Y - Jdot_h qdot - J_h a0 (J_h's zero entries skipped, the
        // sums bit for bit the full products', `exact_sum`).
        let jh = ws.terms.jacobian_padded();
        let (ax, a0) = (ws.elim.qddot_x(), ws.elim.qddot0());
        for r in 0..ny {
            let terms = Terms::<NV>::of((0..NV).map(|k| jh[(r, k)]));
            let row = &mut ws.a_eq[r * NQP..(r + 1) * NQP];
            for (c, a) in row.iter_mut().enumerate() {
                let col = &ax.as_slice()[c * NV..(c + 1) * NV];
                *a = terms.dot(col).unwrap_or_else(|| full_dot(NV, |k| jh[(r, k)], |k| col[k]));
            }
            let jh_a0 = terms.dot(a0.as_slice()).unwrap_or_else(|| full_dot(NV, |k| jh[(r, k)], |k| a0[k]));
            ws.b_eq[r] = ws.y_cmd[r] - ws.terms.jdot_qdot()[r] - jh_a0;
        }

        // Wrench rows: (S Gx + [0, W R]) x <= -S G0, the rows of S sparse (a few wrench
        // components each): their zero terms skipped, the sums bit for bit the full products'
        // (`exact_sum`).
        let (s, w) = (ws.rows.gamma_coefficients(), ws.rows.zeta_coefficients());
        let (rot, gx, g0) = (ws.elim.torso_rotation(), ws.elim.gamma_x(), ws.elim.gamma0());
        let m_wr = ws.rows.len();
        for r in 0..m_wr {
            let terms = Terms::<NC_MAX>::of((0..NC_MAX).map(|k| s[(r, k)]));
            let row = &mut ws.a_in[r * NQP..(r + 1) * NQP];
            let col = |c: usize| &gx.as_slice()[c * NC_MAX..(c + 1) * NC_MAX];
            let full = |c: usize| full_dot(NC_MAX, |k| s[(r, k)], |k| col(c)[k]);
            let zeta_part = |c: usize| if c >= NU { full_dot(3, |k| w[(r, k)], |k| rot[(k, c - NU)]) } else { 0.0 };
            // Two columns at a time (sharing the loads of the row's terms).
            for c in (0..NQP - 1).step_by(2) {
                let (s0, s1) = terms.dot2(col(c), col(c + 1));
                row[c] = s0.unwrap_or_else(|| full(c)) + zeta_part(c);
                row[c + 1] = s1.unwrap_or_else(|| full(c + 1)) + zeta_part(c + 1);
            }
            let c = NQP - 1;
            row[c] = terms.dot(col(c)).unwrap_or_else(|| full(c)) + zeta_part(c);
            let sg0 = terms.dot(g0.as_slice()).unwrap_or_else(|| full_dot(NC_MAX, |k| s[(r, k)], |k| g0[k]));
            ws.b_in[r] = -sg0;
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

#[cfg(test)]
mod tests {
    use super::{pattern, pattern_nnz};

    #[test]
    fn pattern_nnz_counts_the_patterns_entries() {
        for ny in 0..=6 {
            for m_dense in [0, 1, 16, 40, 64] {
                let p = pattern(ny, m_dense, false);
                assert_eq!(pattern_nnz(ny, m_dense), (p.nnz_a_eq(), p.nnz_a_in()), "ny {ny}, m_dense {m_dense}");
            }
        }
    }
}
