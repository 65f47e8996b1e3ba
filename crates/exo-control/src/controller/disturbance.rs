//! The joint-torque disturbance the plant adds to the motors' (a user's knee spasticity, a weak
//! motor), estimated from the foot and seat force sensors, and given to the QP as a known torque.
//!
//! The QP's dynamics (eq. 1) know only the commanded torques u. A torque d the controller does
//! not command shifts every contact wrench by `Gu d` (`Gu`, the first [`NU`] columns of the
//! elimination's `Gx`): while seated a leg is a closed chain, so a knee's 15 N m flexion reaches
//! the floor as a horizontal foot force the friction cone cannot carry (Table 5). The sensors see
//! a part of it: each foot's Fz, Mx, My in sole axes from its four corner forces, and the seat's
//! vertical force; and the accelerations see its share in the free directions. Each tick, on the
//! wrenches predicted at the current state under the last command x = [u; zeta] (what the plant
//! held over the step that ended here) and on the acceleration innovation e (the measured
//! (qdot - qdot_last) / dt against the last solution's expected qddot, which had d in it):
//!
//! ```text
//! r = m - S (G0 + Gx x) - S Gu d        (m: measured, S: the measured components)
//! d <- d + gain (A^T W A + wa Au^T Au + ridge I)^-1 (A^T W r + wa Au^T e)
//! ```
//!
//! with A = S Gu and Au (Ax's first [`NU`] columns) restricted to the estimated joints. `W`
//! makes a moment residual of [`MOMENT_SCALE_M`] N m weigh as one of 1 N; `wa` is
//! [`DisturbanceSettings::acceleration_weight`]. The ridge keeps the estimate where the sensors
//! see nothing: a torque pattern that only squeezes a closed chain (the feet pushed forward and
//! the seat back, the feet apart) changes no vertical force and no acceleration. The first frame,
//! the person seated with the motors off, takes the whole step (`gain` 1). The estimate enters
//! the QP as `h - B d` ([`super::elimination::ContactElimination::add_joint_torque`]).
//!
//! The update is frozen while the sensors see a contact the domain's model lacks (the chair
//! still loaded in a standing stage), since that force would be read as a torque.

use nalgebra::{SMatrix, SVector};

use super::elimination::{ContactElimination, NC_MAX, NQP, NU, NV};
use super::error::ControlError;
use super::exact_sum::{full_dot, zero_times, Terms};
use super::sole::SoleCorners;
use crate::contact::Contact;

/// Rows of the measurement: Fz, Mx, My of each foot, and the seat's Fz.
const NM: usize = 7;
/// A moment residual of this many N m weighs as a force residual of 1 N (about half a sole's
/// length), m.
pub const MOMENT_SCALE_M: f64 = 0.1;

/// Settings of the [`DisturbanceObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceSettings {
    /// Estimate and compensate (default true); false gives the paper's controller.
    pub enabled: bool,
    /// The joints whose disturbance is estimated (default all twelve: with the sagittal six
    /// alone a weak frontal or rotation motor was read as a sagittal torque, and the
    /// all-right-motors deficiency fell).
    pub joints: [bool; NU],
    /// The share of a tick's least-squares correction taken (default 0.05: a 20-tick time
    /// constant; in (0, 1]). Chosen over 0.05-1 on the robustness study's cases: from 0.3 on, the
    /// encoders' quantisation noise (2^17 counts, 200 Hz filter) moved the estimate enough to break
    /// a foot's torsion cone (acceleration weight 1).
    pub gain: f64,
    /// The ridge relative to the mean diagonal of the normal matrix (default 1e-3; > 0).
    pub ridge: f64,
    /// The weight of a 1 rad/s^2 (or m/s^2) acceleration innovation against a 1 N force
    /// residual (default 0.3; >= 0). The accelerations see what the vertical force sensors do
    /// not (the all-right-motors deficiency fails without them, at 1e-2); at 1 with gain 0.1 the
    /// IMU bias and the quantised encoders' crouch failed.
    pub acceleration_weight: f64,
    /// The estimate's bound on each joint, N m (default 60; > 0).
    pub max_nm: f64,
    /// A foot whose four sensors all read under 1 N while the model expects more than this
    /// load, N, is dead: the estimate holds (default 20).
    pub dead_foot_n: f64,
    /// The seat force, N, above which a stage without the chair freezes the estimate
    /// (default 5).
    pub chair_contact_n: f64,
}

impl Default for DisturbanceSettings {
    fn default() -> Self {
        DisturbanceSettings {
            enabled: true,
            joints: [true; NU],
            gain: 0.05,
            ridge: 1e-3,
            acceleration_weight: 0.3,
            max_nm: 60.0,
            dead_foot_n: 20.0,
            chair_contact_n: 5.0,
        }
    }
}

impl DisturbanceSettings {
    /// Checks every field (a typed error naming it).
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.gain.is_finite() && self.gain > 0.0 && self.gain <= 1.0) {
            return Err(ControlError::BadSetting { field: "disturbance.gain" });
        }
        if !(self.ridge.is_finite() && self.ridge > 0.0) {
            return Err(ControlError::BadSetting { field: "disturbance.ridge" });
        }
        if !(self.max_nm.is_finite() && self.max_nm > 0.0) {
            return Err(ControlError::BadSetting { field: "disturbance.max_nm" });
        }
        if !(self.acceleration_weight.is_finite() && self.acceleration_weight >= 0.0) {
            return Err(ControlError::BadSetting { field: "disturbance.acceleration_weight" });
        }
        if !(self.dead_foot_n.is_finite() && self.dead_foot_n >= 0.0) {
            return Err(ControlError::BadSetting { field: "disturbance.dead_foot_n" });
        }
        if !(self.chair_contact_n.is_finite() && self.chair_contact_n >= 0.0) {
            return Err(ControlError::BadSetting { field: "disturbance.chair_contact_n" });
        }
        Ok(())
    }
}

/// What the observer reads at a tick.
#[derive(Debug, Clone, Copy)]
pub struct ForceReadings<'a> {
    /// The four corner forces under each foot, `[right, left]` ([`super::Sensors`]' order).
    pub foot_forces: &'a [[f64; 4]; 2],
    /// The seat's vertical force, when fitted.
    pub seat_force: Option<f64>,
    /// The command the plant held over the step that ended at this frame: [u; zeta].
    pub last_command: &'a SVector<f64, NQP>,
    /// The measured acceleration over that step minus the one its solution expected,
    /// (qdot - qdot_last) / dt - qddot_expected (18; `None` at the first tick or after a
    /// fault).
    pub acceleration_innovation: Option<&'a SVector<f64, NV>>,
}

/// The estimate (module docs).
#[derive(Debug, Clone)]
pub struct DisturbanceObserver {
    settings: DisturbanceSettings,
    corners: [SoleCorners; 2],
    estimate: [f64; NU],
    started: bool,
}

impl DisturbanceObserver {
    /// An observer for the soles' sensor layouts `corners` (`[right, left]`).
    pub fn new(settings: DisturbanceSettings, corners: [SoleCorners; 2]) -> Result<Self, ControlError> {
        settings.validate()?;
        Ok(DisturbanceObserver { settings, corners, estimate: [0.0; NU], started: false })
    }

    /// The current estimate, N m (joint order; zeros when disabled).
    pub fn estimate(&self) -> &[f64; NU] {
        &self.estimate
    }

    /// Updates the estimate on the wrenches `elim` predicts at this tick's state (its
    /// [`ContactElimination::update`] done, no disturbance added yet) and the readings; returns
    /// the new estimate. Allocation-free.
    pub fn update(&mut self, elim: &ContactElimination, readings: &ForceReadings<'_>) -> &[f64; NU] {
        if !self.settings.enabled {
            return &self.estimate;
        }
        let has_chair = elim.contacts().any(|c| c == Contact::Chair);
        if !has_chair && readings.seat_force.is_some_and(|f| f > self.settings.chair_contact_n) {
            return &self.estimate;
        }
        let mut s = SMatrix::<f64, NM, NC_MAX>::zeros();
        let mut m = SVector::<f64, NM>::zeros();
        let mut w = SVector::<f64, NM>::zeros();
        for k in 0..elim.contacts().len() {
            let (Some((contact, offset, _)), Some(rot)) = (elim.contact(k), elim.contact_rotation(k)) else {
                continue;
            };
            let foot = match contact {
                Contact::RightFoot => 0,
                Contact::LeftFoot => 1,
                Contact::Chair => {
                    if let Some(f) = readings.seat_force {
                        s[(6, offset + 2)] = 1.0;
                        (m[6], w[6]) = (f, 1.0);
                    }
                    continue;
                }
            };
            // Sole axes: f_s = R^T F, m_s = R^T M; Fz = f_s.z, Mx = m_s.x, My = m_s.y.
            let r = 3 * foot;
            for c in 0..3 {
                s[(r, offset + c)] = rot[(c, 2)];
                s[(r + 1, offset + 3 + c)] = rot[(c, 0)];
                s[(r + 2, offset + 3 + c)] = rot[(c, 1)];
            }
            let [fz, mx, my] = self.corners[foot].wrench(&readings.foot_forces[foot]);
            m[r] = fz;
            m[r + 1] = mx;
            m[r + 2] = my;
            w[r] = 1.0;
            w[r + 1] = 1.0 / (MOMENT_SCALE_M * MOMENT_SCALE_M);
            w[r + 2] = w[r + 1];
        }
        let gx = elim.gamma_x();
        // A foot whose four sensors read nothing where the model expects load is dead (stuck or
        // not yet loaded, as rapier's first frame): no update this tick.
        // The wrenches under the last command, once for the dead-foot check and the residual.
        let under_last = elim.gamma0() + gx * readings.last_command;
        for (foot, forces) in readings.foot_forces.iter().enumerate() {
            let r = 3 * foot;
            let expected = (s.row(r) * under_last)[0];
            if expected > self.settings.dead_foot_n && forces.iter().all(|f| f.abs() < 1.0) {
                return &self.estimate;
            }
        }
        let d = SVector::<f64, NQP>::from_fn(|i, _| if i < NU { self.estimate[i] } else { 0.0 });
        let predicted = s * (under_last + gx * d);
        let residual = m - predicted;
        // The products below skip the terms known to be zero (S's sparse rows, the columns of
        // the joints not estimated and of zeta, zeros of A and Au), every entry bit for bit the
        // full product's (`exact_sum`); Au^T Au is symmetric entry for entry, so its upper
        // triangle is its lower one.
        let on = |j: usize| j < NU && self.settings.joints[j];
        let mut a = SMatrix::<f64, NM, NQP>::zeros();
        for r in 0..NM {
            let terms = Terms::<NC_MAX>::of((0..NC_MAX).map(|k| s[(r, k)]));
            for j in (0..NU).filter(|&j| on(j)) {
                let col = &gx.as_slice()[j * NC_MAX..(j + 1) * NC_MAX];
                a[(r, j)] = terms.dot(col).unwrap_or_else(|| full_dot(NC_MAX, |k| s[(r, k)], |k| col[k]));
            }
        }
        let aw = SMatrix::<f64, NQP, NM>::from_fn(|i, r| a[(r, i)] * w[r]);
        let mut normal = SMatrix::<f64, NQP, NQP>::from_fn(|i, j| match (on(i), on(j)) {
            (true, true) => full_dot(NM, |r| aw[(i, r)], |r| a[(r, j)]),
            (false, _) => zero_times(a.column(j).as_slice()),
            (true, false) => zero_times(aw.row(i).transpose().as_slice()),
        });
        let mut rhs = aw * residual;
        if let Some(innovation) = readings.acceleration_innovation {
            let wa = self.settings.acceleration_weight;
            let au = elim.qddot_x().as_slice();
            let col = |j: usize| on(j).then(|| &au[j * NV..(j + 1) * NV]);
            for j in 0..NQP {
                for i in j..NQP {
                    let p = match (col(i), col(j)) {
                        (Some(ci), Some(cj)) => full_dot(NV, |k| ci[k], |k| cj[k]),
                        (Some(c), None) | (None, Some(c)) => zero_times(c),
                        (None, None) => 0.0,
                    };
                    let t = p * wa;
                    normal[(i, j)] += t;
                    if i != j {
                        normal[(j, i)] += t;
                    }
                }
            }
            for (i, r) in rhs.iter_mut().enumerate() {
                let p = match col(i) {
                    Some(c) => full_dot(NV, |k| c[k], |k| innovation[k]),
                    None => zero_times(innovation.as_slice()),
                };
                *r += p * wa;
            }
        }
        let scale = (0..NU).map(|i| normal[(i, i)]).sum::<f64>() / NU as f64;
        if !(scale.is_finite() && scale > 0.0) {
            return &self.estimate;
        }
        for i in 0..NQP {
            normal[(i, i)] += self.settings.ridge * scale;
        }
        let Some(chol) = normal.cholesky() else { return &self.estimate };
        let step = chol.solve(&rhs);
        let gain = if self.started { self.settings.gain } else { 1.0 };
        self.started = true;
        let max = self.settings.max_nm;
        for (i, e) in self.estimate.iter_mut().enumerate() {
            let v = *e + gain * step[i];
            *e = if v.is_finite() { v.clamp(-max, max) } else { *e };
        }
        &self.estimate
    }
}
