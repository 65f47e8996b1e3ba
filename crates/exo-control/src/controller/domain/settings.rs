//! The settings of the SU and SP controllers ([`DomainSettings`], [`SpSettings`]) and Table 8's
//! torque bounds.

use super::super::elimination::NU;
use super::super::error::ControlError;
use crate::outputs::{TrackingGains, MAX_OUTPUTS};
use crate::qp::{QpBackend, QpSettings};

/// Table 8's maximum torques (N m; the paper's "N" read as N m), in joint order
/// (`EXO_JOINT_ORDER[6..]`: left hip frontal, transverse, sagittal, knee, ankle sagittal, Henke,
/// then the right leg). The same values as `assets/urdf/limits.json`'s `torque_max_nm`.
pub const TABLE8_TORQUE_MAX_NM: [f64; NU] =
    [350.0, 180.0, 219.0, 219.0, 192.0, 90.0, 350.0, 180.0, 219.0, 219.0, 192.0, 90.0];

/// Settings shared by the SU and SP controllers of a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DomainSettings {
    /// The gains of eq. 18 (default: Kp 100, Kd 20 on every output).
    pub gains: TrackingGains,
    /// The user-force weight alpha of eq. 34 and 44 (default 100; > 0). The paper gives no value
    /// ("a large alpha keeps zeta near zeta*"). 100: 1 N of user-force change costs as much as
    /// 10 N m of torque change. The user supplies zeta*, the optimum's force; at alpha = 1 the
    /// nominal chair-to-stand's controller expected up to 108 N of the user where the optimum
    /// plans 25 N, and the mismatch grew its tracking error 20-fold (0.23 against 0.04 at 100;
    /// 1000 changes little more).
    pub alpha: f64,
    /// Torque bounds |u_i| <= `torque_max_nm[i]` (default [`TABLE8_TORQUE_MAX_NM`]; > 0).
    pub torque_max_nm: [f64; NU],
    /// Half-width of the band the world-y user force is kept in, N (default 1; > 0).
    pub zeta_lateral_max_n: f64,
    /// Weight of |A_eq x - b_eq|^2 in the soft-equality fallback (default 1e4: 1 rad/s^2 of
    /// output-acceleration error weighs as 100 N m of torque change; > 0).
    pub soft_equality_weight: f64,
    /// The QP solver's settings (default [`QpSettings::default`] without Ruiz equilibration:
    /// with [`DomainSettings::cost_scale`] the nominal motions take 4-5 interior-point
    /// iterations a tick, against 14-18 with Clarabel's equilibration, which scales the cost
    /// back down; benches/README.md). The soft-equality fallback is always equilibrated.
    pub qp: QpSettings,
    /// The QP solver ([`QpBackend::default`]: Clarabel with std, the embedded one without;
    /// [`QpBackend::Embedded`]: the no_std dual active-set solver, whose own defaults replace
    /// `qp`'s tolerances).
    pub backend: QpBackend,
    /// The factor the QP's cost is multiplied by (default 1e3; > 0); the minimiser is the same.
    /// It sets the balance of cost and rows in Clarabel's initial point (a least-squares solve
    /// of the KKT system with unit scalings): the larger, the nearer the start is to the cost's
    /// minimiser, the feedforward (u*, zeta*) the optimal motion made feasible. Nominal motions:
    /// about 10 iterations a tick at 1, 6 at 1e2, 5 at 1e3, 4 from 1e4 on; but from 1e4 on the
    /// crouch motion's closed loop ends 2-3 mN m outside a foot's torsion cone (the solution
    /// meets its rows less tightly), hence 1e3. Clarabel's tolerances stay relative.
    pub cost_scale: f64,
    /// How far inside its sole each foot's own centre of pressure is kept, m (default 0.01; at
    /// least 0 and less than half the sole's width). Not in the paper (`contact_rows`); the
    /// motions keep theirs 0.02 m inside.
    pub foot_cop_margin_m: f64,
    /// The share of each contact's friction and torsion cones (eq. 9-11) the QP may use
    /// (default 0.8; in (0, 1]). Not in the paper. The motions are planned in the same share
    /// (`trajectories/`, `Settings.friction_share` and `torsion_share`); the rest is left for the
    /// wrench the controller cannot see: a spastic knee's torque partly squeezes the seated
    /// chain (feet forward, seat back) without changing any vertical force the sensors read, and
    /// at the full cone (1) the feet of Table 5's cases left theirs by 3.6-8.2 N in the first
    /// ticks, at 0.9 by 1.0-2.4 N (docs/robustness/README.md).
    pub cone_share: f64,
    /// Keep the contact wrenches feasible: the friction, torsion, CoP and ZMP rows of eq. 34
    /// (default true). False gives Section VIII's baseline QP I/O controller: the torque and
    /// user-force error under the dynamics and the torque bounds only.
    pub contact_constraints: bool,
    /// Track the outputs in the least-squares sense (default false): the law's QP is the
    /// soft-equality one, |A_eq x - b_eq|^2 weighted by `soft_equality_weight` in the cost
    /// instead of the equality rows. For output sets with more rows than the contacts leave
    /// degrees of freedom (the literature's six of eq. 36 in the 3-DoF sitting domain), which
    /// no equality-constrained QP can hold; Section VIII's baseline uses it in every domain.
    pub soft_outputs: bool,
}

impl Default for DomainSettings {
    fn default() -> Self {
        DomainSettings {
            gains: TrackingGains::default(),
            alpha: 100.0,
            torque_max_nm: TABLE8_TORQUE_MAX_NM,
            zeta_lateral_max_n: 1.0,
            soft_equality_weight: 1e4,
            qp: QpSettings { equilibrate: false, ..QpSettings::default() },
            backend: QpBackend::default(),
            cost_scale: 1e3,
            foot_cop_margin_m: 0.01,
            cone_share: 0.8,
            contact_constraints: true,
            soft_outputs: false,
        }
    }
}

impl DomainSettings {
    /// Checks every field's range; the error names the field.
    pub(super) fn validate(&self) -> Result<(), ControlError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.alpha) {
            return Err(ControlError::BadSetting { field: "alpha" });
        }
        if !self.torque_max_nm.iter().all(|v| positive(*v)) {
            return Err(ControlError::BadSetting { field: "torque_max_nm" });
        }
        if !positive(self.zeta_lateral_max_n) {
            return Err(ControlError::BadSetting { field: "zeta_lateral_max_n" });
        }
        if !positive(self.soft_equality_weight) {
            return Err(ControlError::BadSetting { field: "soft_equality_weight" });
        }
        if !positive(self.cost_scale) {
            return Err(ControlError::BadSetting { field: "cost_scale" });
        }
        if !(positive(self.cone_share) && self.cone_share <= 1.0) {
            return Err(ControlError::BadSetting { field: "cone_share" });
        }
        Ok(())
    }
}

/// Settings of the SP controller's set-point regulation (Section VI-B).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpSettings {
    /// Kp, Kd of eq. 18 on the six set-point outputs (default Kp 100, Kd 20).
    pub gains: TrackingGains,
    /// Integral gain on the mean knee, s^-3 (default 100; the error dynamics
    /// s^3 + Kd s^2 + Kp s + Ki are stable for 0 <= Ki < Kd Kp = 2000; >= 0).
    pub ki_knee: f64,
    /// Bound on the knee integral, rad s (default 0.05; > 0): anti-windup.
    pub integral_max: f64,
    /// The look-ahead dt of the joint bounds on q(t + dt), s (default 1e-3, the tick; > 0).
    pub joint_bound_dt: f64,
}

impl SpSettings {
    /// Checks every field's range; the error names the field.
    pub(super) fn validate(&self) -> Result<(), ControlError> {
        self.gains.validate(MAX_OUTPUTS)?;
        if !(self.ki_knee.is_finite() && self.ki_knee >= 0.0) {
            return Err(ControlError::BadSetting { field: "ki_knee" });
        }
        for (field, v) in [("integral_max", self.integral_max), ("joint_bound_dt", self.joint_bound_dt)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControlError::BadSetting { field });
            }
        }
        Ok(())
    }
}

impl Default for SpSettings {
    fn default() -> Self {
        SpSettings { gains: TrackingGains::default(), ki_knee: 100.0, integral_max: 0.05, joint_bound_dt: 1e-3 }
    }
}
