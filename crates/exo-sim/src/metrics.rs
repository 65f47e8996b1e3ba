//! The metrics of Section VII-A over a [`Run`], per run and per stage, and the success rule
//! (README, "Success"), as the [`Summary`] written to `summary.json`.
//!
//! Everything is computed from the tick samples (the plant's wrenches, accelerations and ZMP
//! under the held inputs at each tick's end); the contact violations also take the plant's own
//! record, which samples every RK4 substep.

use std::path::Path;

use exo_control::controller::{support_polygon, Fallback, Phase};
use exo_control::outputs::OutputSet;
use exo_control::plan::ZmpPolygon;
use exo_dynamics::{Data, Model, EXO_JOINT_ORDER};
use serde::Serialize;

use crate::closed_loop::{Run, Sample};
use crate::model_summary::read_sidecar;
use crate::outcome::{Ending, Outcome};
use crate::plants::ContactSet;
use crate::plants::Slip;

/// The nominal user's comfort band of the torso pitch acceleration, deg/s^2 (Section V-1).
pub const PITCH_ACC_BAND_DEG_S2: [f64; 2] = [-660.0, 494.0];
/// Feet friction and torsion excess that still passes, N or N m. The paper fails "even small
/// violations of the feet friction constraints", and its verdicts place the line: it passes
/// chair-to-stand's right-knee spasticity with 0.16 N at the left foot and fails 13.5 N (User
/// 1), 14.5 N (knee deficiency) and 55 N (left-knee spasticity) (Section VII-B, E, F).
pub const FEET_TOLERANCE: f64 = 1.0;
/// Chair friction excess that still passes, N: the paper passes "fairly small" chair
/// violations (the user's arms or a higher-friction seat absorb them): 28.7 N (chair-to-stand,
/// right-knee spasticity) and 20.7 N (the crouch, right knee), and fails 42.2 N (the crouch,
/// every right motor deficient) and 52.5 N (User 1) (Section VII-B, E, F).
pub const CHAIR_FRICTION_TOLERANCE_N: f64 = 30.0;
/// Joint-limit excess (Table 7) that still passes, deg.
pub const JOINT_TOLERANCE_DEG: f64 = 0.1;
/// ZMP excess outside the support polygon that still passes, m.
pub const ZMP_TOLERANCE_M: f64 = 1e-3;
/// SP steady-state errors that count as standing at the set point: m and rad.
pub const STEADY_STATE_TOLERANCE: [f64; 2] = [0.02, 0.05];
/// The final CoM must be at least this fraction of the motion's final CoM height.
pub const FINAL_COM_HEIGHT_FRACTION: f64 = 0.95;
/// The failure when the final CoM is not over SP_feet.
pub const COM_NOT_OVER_FEET: &str = "final CoM not over the feet";
/// Window at the end of the stopping stage over which the steady-state error is taken, s.
pub const STEADY_STATE_WINDOW_S: f64 = 0.5;

/// Friction excesses along world x and y, N.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Axes {
    /// Along x.
    pub x: f64,
    /// Along y.
    pub y: f64,
}

impl Axes {
    /// The larger of the two axes.
    pub fn max(&self) -> f64 {
        self.x.max(self.y)
    }
    fn merge(&mut self, o: &Axes) {
        self.x = self.x.max(o.x);
        self.y = self.y.max(o.y);
    }
}

/// Violations of a run or a stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ViolationSummary {
    /// Largest excess of a joint over its Table 7 bounds, deg.
    pub joint_deg: f64,
    /// Largest friction-cone excess of a foot, N.
    pub friction_feet_n: Axes,
    /// Largest friction-cone excess of the chair, N.
    pub friction_chair_n: Axes,
    /// Largest torsional excess |Mz| - gamma Fz of a foot, N m.
    pub torsion_feet_nm: f64,
    /// Largest distance of the ZMP outside the stage's support polygon, m.
    pub zmp_m: f64,
    /// Largest excess of a commanded torque over Table 8's maximum, N m.
    pub torque_nm: f64,
    /// Whether a foot's vertical force went negative.
    pub foot_lift_off: bool,
    /// Largest distance of a foot's own centre of pressure outside its sole, m: the foot
    /// would roll on a rigid sole (reported, not judged: the paper constrains the ZMP of all
    /// the contacts together, not each foot's).
    pub foot_cop_m: f64,
}

impl ViolationSummary {
    fn merge(&mut self, o: &ViolationSummary) {
        self.joint_deg = self.joint_deg.max(o.joint_deg);
        self.friction_feet_n.merge(&o.friction_feet_n);
        self.friction_chair_n.merge(&o.friction_chair_n);
        self.torsion_feet_nm = self.torsion_feet_nm.max(o.torsion_feet_nm);
        self.zmp_m = self.zmp_m.max(o.zmp_m);
        self.torque_nm = self.torque_nm.max(o.torque_nm);
        self.foot_lift_off |= o.foot_lift_off;
        self.foot_cop_m = self.foot_cop_m.max(o.foot_cop_m);
    }
}

/// One stage of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DomainSummary {
    /// `sitting`, `stand1`, `stand2`, `stopping`.
    pub name: String,
    /// The motion domain tracked (`stopping` for SP).
    pub motion_domain: String,
    /// Start, s.
    pub start: f64,
    /// End, s.
    pub end: f64,
    /// Largest |y| of the stage (output units: those of the virtual constraints; SP: m, rad).
    pub max_tracking_error: f64,
    /// Torso pitch acceleration extremes, deg/s^2.
    pub max_pitch_acc_deg_s2: f64,
    /// As above.
    pub min_pitch_acc_deg_s2: f64,
    /// Largest norm of the user force the controller expected (both hands), N.
    pub max_user_force_n: f64,
    /// Smallest distance of the ZMP inside the stage's support polygon (negative: outside), m.
    pub min_zmp_margin_m: f64,
    /// The stage's violations.
    pub violations: ViolationSummary,
}

/// QP statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct QpSummary {
    /// Controller ticks.
    pub ticks: usize,
    /// Ticks whose command came from a fallback.
    pub fallbacks: usize,
    /// Of those, ticks that held the last command (no QP solved).
    pub holds: usize,
    /// The most interior-point iterations of a tick.
    pub max_iterations: u32,
    /// Ticks with a sensor fault.
    pub sensor_faults: usize,
}

/// The `summary.json` of a run (every field documented in the README). `Default` is an empty
/// summary (for tests that rank summaries).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Summary {
    /// `chair-to-stand` or `chair-to-crouch-to-stand`: the motion the controller ran (its
    /// meta name, hyphenated; a pinned `--motion-file` is named by its file, not by `--motion`).
    pub motion: String,
    /// The plant simulated: `ideal` or `rapier`.
    pub plant: String,
    /// The plant's model.
    pub user: String,
    /// Chair height, m.
    pub chair_height_m: f64,
    /// `nominal`, `zero` or the factor.
    pub user_force: String,
    /// `left:15` ... or null.
    pub spasticity: Option<String>,
    /// `r_knee:0.15` ... or null.
    pub torque_deficiency: Option<String>,
    /// The injected sensor and actuator faults (`encoder:131072`, `latency:1`, ...; empty:
    /// none).
    pub faults: Vec<String>,
    /// How the run ended ([`Outcome`]'s name: `success`, `stood`, `aborted_seated`,
    /// `aborted_standing`, `fell`, `unfinished`).
    pub outcome: String,
    /// The controller's abort, or null.
    pub abort: Option<AbortSummary>,
    /// The success rule's verdict.
    pub success: bool,
    /// The criteria that failed (empty on success).
    pub failures: Vec<String>,
    /// The stages in order.
    pub domains: Vec<DomainSummary>,
    /// Largest |y| over the SU stages.
    pub max_tracking_error: f64,
    /// SP steady-state error, positions (CoM x, y), m: max over the last 0.5 s.
    pub max_steady_state_error_pos_m: f64,
    /// SP steady-state error, angles (knees, pitch, yaw), rad: max over the last 0.5 s.
    pub max_steady_state_error_angle_rad: f64,
    /// Torso pitch acceleration extremes, deg/s^2.
    pub max_pitch_acc_deg_s2: f64,
    /// As above.
    pub min_pitch_acc_deg_s2: f64,
    /// Largest norm of the expected user force, N.
    pub max_user_force_n: f64,
    /// Smallest ZMP margin, m.
    pub min_zmp_margin_m: f64,
    /// The run's violations.
    pub violations: ViolationSummary,
    /// QP statistics.
    pub qp: QpSummary,
    /// When the plant left the chair, s.
    pub lift_off_s: Option<f64>,
    /// Largest contact drift at a tick's end, m.
    pub max_constraint_drift_m: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// CoM height at the end, m.
    pub final_com_height_m: f64,
    /// The motion's CoM height at its last knot, m.
    pub nominal_final_com_height_m: f64,
    /// Why the simulation stopped early (the plant's dynamics failed on a diverged state), or
    /// null.
    pub stopped: Option<String>,
    /// The first fault the controller reported (a sensor check or its watchdog), with its
    /// time, or null; `qp.sensor_faults` counts the ticks.
    pub first_fault: Option<String>,
    /// The rapier plant's contacts: how far they slid, foot lift-offs and rolls (null on the
    /// ideal plant, whose contacts cannot give way).
    pub slip: Option<Slip>,
    /// How the controller's motion came from the motion library: its user, its estimate of
    /// the chair and that estimate's error, the cells and their weights (null: a pinned
    /// motion file).
    pub plan: Option<crate::plan::LibraryPlan>,
}

/// The controller's abort as `summary.json` records it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AbortSummary {
    /// Its trigger: `qp_fallback`, `lift_off_late`, `user_force`, `sensor_fault`.
    pub reason: String,
    /// What it did: `seated`, `standing`, `descent`.
    pub mode: String,
    /// When it began, s.
    pub t_s: f64,
}

/// Why the metrics could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum MetricsError {
    /// The limits sidecar.
    #[error(transparent)]
    Sidecar(#[from] crate::model_summary::SummaryError),
    /// A model evaluation.
    #[error("dynamics: {0}")]
    Dynamics(#[from] exo_dynamics::DynError),
    /// The SP outputs.
    #[error("outputs: {0}")]
    Outputs(#[from] exo_control::outputs::OutputError),
    /// A polygon.
    #[error("controller: {0}")]
    Control(#[from] exo_control::controller::ControlError),
    /// The run has no samples.
    #[error("the run has no samples")]
    Empty,
}

/// The summary of `run`; `root` holds `assets/urdf/limits.json` (Table 7, 8) and `model` is the
/// controller's model (for the SP outputs).
pub fn summarize(run: &Run, root: &Path, model: &Model) -> Result<Summary, MetricsError> {
    let last = run.samples.last().ok_or(MetricsError::Empty)?;
    let sidecar = read_sidecar(&root.join("assets/urdf/limits.json"))?;
    let mut bounds = [(f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY); 12];
    for (k, b) in bounds.iter_mut().enumerate() {
        if let Some(j) = sidecar.get(EXO_JOINT_ORDER[6 + k]) {
            *b = (j.opt_lower_rad, j.opt_upper_rad, j.torque_max_nm);
        }
    }
    let meta = &run.motion.meta;
    let both = exo_control::controller::contact_rows::HalfPlanes::from_polygon(support_polygon(
        &meta.support_polygons,
        ZmpPolygon::SpBothOpt,
    ))?;
    let feet = exo_control::controller::contact_rows::HalfPlanes::from_polygon(support_polygon(
        &meta.support_polygons,
        ZmpPolygon::SpFeetOpt,
    ))?;
    let f = &meta.friction;

    // Stages, in order of appearance.
    let mut domains: Vec<DomainSummary> = Vec::new();
    let mut qp = QpSummary { ticks: run.samples.len(), ..QpSummary::default() };
    for s in &run.samples {
        if domains.last().map(|d| d.name.as_str()) != Some(s.phase.name()) {
            let motion_domain = run.motion.domains.get(s.domain).map_or("stopping".to_string(), |d| d.name.clone());
            domains.push(DomainSummary {
                name: s.phase.name().to_string(),
                motion_domain,
                start: s.t - run.sim_s / run.samples.len() as f64,
                end: s.t,
                max_tracking_error: 0.0,
                max_pitch_acc_deg_s2: f64::NEG_INFINITY,
                min_pitch_acc_deg_s2: f64::INFINITY,
                max_user_force_n: 0.0,
                min_zmp_margin_m: f64::INFINITY,
                violations: ViolationSummary::default(),
            });
        }
        let Some(d) = domains.last_mut() else { continue };
        d.end = s.t;
        d.max_tracking_error = d.max_tracking_error.max(s.y[..s.ny].iter().fold(0.0, |m, v| m.max(v.abs())));
        let pitch_acc = s.qddot[4].to_degrees();
        d.max_pitch_acc_deg_s2 = d.max_pitch_acc_deg_s2.max(pitch_acc);
        d.min_pitch_acc_deg_s2 = d.min_pitch_acc_deg_s2.min(pitch_acc);
        let zeta = s.zeta_expected;
        d.max_user_force_n = d.max_user_force_n.max((zeta[0] * zeta[0] + zeta[1] * zeta[1] + zeta[2] * zeta[2]).sqrt());
        let polygon = if matches!(s.phase, Phase::Sitting | Phase::Stand1) { &both } else { &feet };
        if s.zmp.iter().all(|v| v.is_finite()) {
            let outside = polygon.violation(s.zmp);
            d.min_zmp_margin_m = d.min_zmp_margin_m.min(-outside);
            d.violations.zmp_m = d.violations.zmp_m.max(outside);
        }
        sample_violations(s, &bounds, f.mu_feet, f.mu_chair, f.gamma_feet_m, &mut d.violations);
        if s.fallback != Fallback::None {
            qp.fallbacks += 1;
        }
        if s.fallback == Fallback::Hold {
            qp.holds += 1;
        }
        qp.max_iterations = qp.max_iterations.max(s.iterations);
        qp.sensor_faults += usize::from(s.fault);
    }

    let mut violations = ViolationSummary::default();
    for d in &domains {
        violations.merge(&d.violations);
    }
    // The plant's own record samples every substep.
    let pv = &run.violations;
    violations.friction_feet_n.merge(&Axes { x: pv.friction_feet_n[0], y: pv.friction_feet_n[1] });
    violations.friction_chair_n.merge(&Axes { x: pv.friction_chair_n[0], y: pv.friction_chair_n[1] });
    violations.torsion_feet_nm = violations.torsion_feet_nm.max(pv.torsion_feet_nm);
    violations.foot_lift_off |= pv.foot_lift_off_samples > 0;

    let su = domains.iter().filter(|d| d.name != Phase::Stopping.name());
    let max_tracking_error = su.map(|d| d.max_tracking_error).fold(0.0, f64::max);
    let (pos, angle) = steady_state(run, model)?;
    let fold = |init: f64, g: fn(&DomainSummary) -> f64, h: fn(f64, f64) -> f64| domains.iter().map(g).fold(init, h);
    let max_pitch = fold(f64::NEG_INFINITY, |d| d.max_pitch_acc_deg_s2, f64::max);
    let min_pitch = fold(f64::INFINITY, |d| d.min_pitch_acc_deg_s2, f64::min);
    let max_user_force = fold(0.0, |d| d.max_user_force_n, f64::max);
    let min_zmp_margin = fold(f64::INFINITY, |d| d.min_zmp_margin_m, f64::min);
    let nominal_final = run.motion.domains.last().and_then(|d| d.knots.last()).map_or(f64::NAN, |k| k.com[2]);
    let final_com = last.com[2];

    let mut failures = Vec::new();
    if let Some(why) = &run.stopped {
        failures.push(format!("the simulation stopped {why}"));
    }
    let phases: Vec<&str> = domains.iter().map(|d| d.name.as_str()).collect();
    if phases != ["sitting", "stand1", "stand2", "stopping"] {
        failures.push(format!("stage sequence {phases:?} is not sitting, stand1, stand2, stopping"));
    }
    if final_com.is_nan() || final_com < FINAL_COM_HEIGHT_FRACTION * nominal_final {
        failures.push(format!(
            "final CoM height {final_com:.3} m below {FINAL_COM_HEIGHT_FRACTION} x {nominal_final:.3} m"
        ));
    }
    if feet.violation([last.com[0], last.com[1]]) > 0.0 {
        failures.push(COM_NOT_OVER_FEET.into());
    }
    if !(pos <= STEADY_STATE_TOLERANCE[0] && angle <= STEADY_STATE_TOLERANCE[1]) {
        failures.push(format!("SP steady-state error {pos:.3} m / {angle:.3} rad"));
    }
    if max_pitch > PITCH_ACC_BAND_DEG_S2[1] || min_pitch < PITCH_ACC_BAND_DEG_S2[0] {
        failures.push(format!(
            "torso pitch acceleration {min_pitch:.0} .. {max_pitch:.0} deg/s^2 outside the comfort band"
        ));
    }
    if violations.friction_feet_n.max() > FEET_TOLERANCE || violations.torsion_feet_nm > FEET_TOLERANCE {
        failures.push(format!(
            "feet friction {:.3} N / torsion {:.3} N m",
            violations.friction_feet_n.max(),
            violations.torsion_feet_nm
        ));
    }
    if violations.foot_lift_off {
        failures.push("a foot's vertical force went negative".into());
    }
    if violations.friction_chair_n.max() > CHAIR_FRICTION_TOLERANCE_N {
        failures.push(format!("chair friction {:.1} N", violations.friction_chair_n.max()));
    }
    if violations.joint_deg > JOINT_TOLERANCE_DEG {
        failures.push(format!("joint limits exceeded by {:.2} deg", violations.joint_deg));
    }
    if violations.zmp_m > ZMP_TOLERANCE_M {
        failures.push(format!("ZMP {:.3} m outside the support polygon", violations.zmp_m));
    }
    if violations.torque_nm > 0.0 {
        failures.push(format!("torque bound exceeded by {:.2} N m", violations.torque_nm));
    }

    let abort = run.samples.iter().find_map(|s| s.abort);
    if let Some(a) = abort {
        failures.push(format!("aborted at t = {:.3} s ({}, {})", a.t, a.reason.name(), a.mode.name()));
    }
    let lifted = foot_lifted_standing(run);
    let outcome = Outcome::of(&Ending {
        diverged: run.stopped.is_some(),
        lowest_com_m: run.samples.iter().map(|s| s.com[2]).fold(f64::INFINITY, f64::min),
        foot_lifted: lifted,
        standing_com_m: nominal_final,
        final_com_m: final_com,
        standing_share: FINAL_COM_HEIGHT_FRACTION,
        stopping: last.phase == Phase::Stopping,
        success: failures.is_empty(),
        abort: abort.map(|a| a.mode),
    });
    let sc = &run.scenario;
    Ok(Summary {
        outcome: outcome.name().into(),
        abort: abort.map(|a| AbortSummary { reason: a.reason.name().into(), mode: a.mode.name().into(), t_s: a.t }),
        motion: run.motion.meta.name.replace('_', "-"),
        plant: run.plant_kind.name().to_string(),
        user: sc.user.name(),
        chair_height_m: run.chair_height,
        user_force: sc.user_force.name(),
        spasticity: sc.spasticity.map(|s| s.name()),
        torque_deficiency: sc.torque_deficiency.map(|d| d.name()),
        faults: sc.faults.names(),
        success: failures.is_empty(),
        failures,
        domains,
        max_tracking_error,
        max_steady_state_error_pos_m: pos,
        max_steady_state_error_angle_rad: angle,
        max_pitch_acc_deg_s2: max_pitch,
        min_pitch_acc_deg_s2: min_pitch,
        max_user_force_n: max_user_force,
        min_zmp_margin_m: min_zmp_margin,
        violations,
        qp,
        lift_off_s: run.lift_off,
        max_constraint_drift_m: run.max_drift_m,
        duration_s: run.sim_s,
        final_com_height_m: final_com,
        nominal_final_com_height_m: nominal_final,
        stopped: run.stopped.clone(),
        first_fault: run.first_fault.clone(),
        slip: run.slip,
        plan: run.plan.clone(),
    })
}

/// Whether a foot pulled the ground (ideal plant: at a tick's end or a substep's) or lifted
/// off (rapier) while the seat did not carry the person: [`Outcome`]'s fall. A foot that
/// unloads while the person sits (a descent landing on the seat) is no fall; the success rule
/// still fails on any pull ([`ViolationSummary::foot_lift_off`]).
fn foot_lifted_standing(run: &Run) -> bool {
    let pulled = |s: &Sample| s.contacts == ContactSet::Standing && (s.gamma[2] < 0.0 || s.gamma[8] < 0.0);
    let pv = &run.violations;
    run.samples.iter().any(pulled)
        || pv.foot_lift_off_samples > pv.foot_lift_off_seated_samples
        || run.slip.as_ref().is_some_and(|s| (0..2).any(|k| s.foot_lift_offs[k] > s.seated_lift_offs[k]))
}

/// A sample's contact, joint and torque violations into `v`.
fn sample_violations(
    s: &Sample,
    bounds: &[(f64, f64, f64); 12],
    mu_feet: f64,
    mu_chair: f64,
    gamma: f64,
    v: &mut ViolationSummary,
) {
    let k = core::f64::consts::FRAC_1_SQRT_2;
    for foot in 0..2 {
        let w = &s.gamma[6 * foot..6 * foot + 6];
        v.foot_lift_off |= w[2] < 0.0;
        v.friction_feet_n.x = v.friction_feet_n.x.max(w[0].abs() - mu_feet * k * w[2]);
        v.friction_feet_n.y = v.friction_feet_n.y.max(w[1].abs() - mu_feet * k * w[2]);
        v.torsion_feet_nm = v.torsion_feet_nm.max(w[5].abs() - gamma * w[2]);
    }
    v.foot_cop_m = v.foot_cop_m.max(s.foot_cop_outside_m[0]).max(s.foot_cop_outside_m[1]);
    if s.contacts == ContactSet::Sitting {
        let c = &s.gamma[12..15];
        v.friction_chair_n.x = v.friction_chair_n.x.max(c[0].abs() - mu_chair * k * c[2]);
        v.friction_chair_n.y = v.friction_chair_n.y.max(c[1].abs() - mu_chair * k * c[2]);
    }
    for (j, &(lo, hi, umax)) in bounds.iter().enumerate() {
        let q = s.q[6 + j];
        v.joint_deg = v.joint_deg.max((lo - q).max(q - hi).to_degrees());
        v.torque_nm = v.torque_nm.max(s.u[j].abs() - umax);
    }
}

/// SP's steady-state errors (positions, angles) over the last [`STEADY_STATE_WINDOW_S`] of the
/// stopping stage: the set-point outputs of eq. 35 against their values at the motion's last
/// knot. Infinite if the run never stopped.
fn steady_state(run: &Run, model: &Model) -> Result<(f64, f64), MetricsError> {
    let Some(target) = run.motion.domains.last().and_then(|d| d.knots.last()) else {
        return Ok((f64::INFINITY, f64::INFINITY));
    };
    let mut data = Data::new(model);
    let mut terms = exo_control::outputs::OutputTerms::new();
    OutputSet::SetPoint.evaluate(model, &mut data, &target.q, &[0.0; 18], &mut terms)?;
    let goal: Vec<f64> = terms.h().to_vec();
    let end = run.samples.last().map_or(0.0, |s| s.t);
    let window: Vec<&Sample> =
        run.samples.iter().filter(|s| s.phase == Phase::Stopping && s.t >= end - STEADY_STATE_WINDOW_S).collect();
    if window.is_empty() {
        return Ok((f64::INFINITY, f64::INFINITY));
    }
    let (mut pos, mut angle) = (0.0f64, 0.0f64);
    for s in window {
        OutputSet::SetPoint.evaluate(model, &mut data, &s.q, &s.qdot, &mut terms)?;
        for (i, (h, g)) in terms.h().iter().zip(&goal).enumerate() {
            if i < 2 {
                pos = pos.max((h - g).abs());
            } else {
                angle = angle.max((h - g).abs());
            }
        }
    }
    Ok((pos, angle))
}
