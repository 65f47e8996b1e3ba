//! The safe abort (issue 20): when the supervisor cannot go on, it stops the sit-to-stand on
//! purpose instead of holding its torques or falling.
//!
//! Triggers, each an [`AbortSettings`] field, counted over consecutive ticks of
//! [`super::Controller::step`]:
//! - the QP falls back ([`super::Fallback`] other than `None`, `Hold` included);
//! - the CoM cannot reach the feet by lift-off time: the sitting stage still runs
//!   [`AbortSettings::lift_off_margin`] past its Bezier's nominal end (t_bez >= 1 + margin)
//!   because the chair is not unloaded;
//! - the expected user force runs far above the plan: |zeta| > ratio |zeta_plan| + margin;
//! - a lasting sensor fault: `step` returning an error.
//!
//! Modes: before lift-off ([`AbortMode::Seated`]) the sitting domain's Bezier is run back to the
//! seated pose (its sub-curve from the seat to the phase reached, reversed, re-anchored on the
//! measured state: [`crate::bezier::BezierOutputs::reverse_to_start`]) by the same SU law on the
//! feet and the chair, and its end held. After it, where the standing set point is reachable
//! (the motion in its last stage, stand 2, with the ZMP inside the feet polygon, or already
//! stopping: [`AbortMode::Standing`]) the SP controller holds the motion's final standing set
//! point, as stopping does; where it is not (stand 1: the CoM still behind the feet), a
//! controlled descent ([`AbortMode::Descent`]): the standing stage's curve run back to its start
//! (the lift-off pose) on the feet (the chair-to-stand's stand 2 back on its stand 1, whose
//! polygon takes in the chair's footprint), then the sitting curve run back onto the seat on the
//! feet and the chair; with the person still near the seat (the `sitting_point` at most
//! [`AbortSettings::sit_back_drop_m`] above it) the sitting curve at once. Once aborted a run
//! never resumes standing.
//!
//! This module holds the settings, the names and the trigger counters; the supervisor acts.

use super::error::ControlError;

/// When the supervisor aborts, and how the return to the seat runs. Ticks are `step` calls (the
/// loop's 1 kHz: 1 tick = 1 ms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbortSettings {
    /// Whether the triggers act at all. Default true.
    pub enabled: bool,
    /// Consecutive ticks of a QP fallback (any but `None`) that abort. Default 100 (0.1 s): the
    /// nominal runs fall back on isolated ticks at a stage switch, never for more than a few in
    /// a row; a tenth of a second of no solved law is a stage the QP cannot follow.
    pub fallback_ticks: u32,
    /// How far past its Bezier's end (in t_bez) the sitting stage may wait for the chair to
    /// unload before aborting. Default 0.5: half the sitting duration (about 0.5 s); the
    /// nominal runs unload the chair at t_bez = 1, a slow user's push may need a little more,
    /// but a chair still loaded half a domain later means the CoM does not reach the feet.
    pub lift_off_margin: f64,
    /// The user force the QP expects is "far above the plan" above this multiple of the plan's
    /// (|zeta| > ratio |zeta_plan| + margin). Default 2.
    pub user_force_ratio: f64,
    /// The absolute part of that bound, N. Default 150 N (about a fifth of a 73 kg user's
    /// weight), so a plan near zero force does not trigger on a small push.
    pub user_force_margin_n: f64,
    /// Consecutive ticks above the user-force bound that abort. Default 200 (0.2 s): a push
    /// that lasts, not one tick's transient.
    pub user_force_ticks: u32,
    /// Consecutive ticks of `step` errors (a sensor or model fault) that abort. Default 50
    /// (50 ms): the watchdog's stale-frame limit is 2.5 ms and the study's foot dropout 20 ms;
    /// a fault longer than twice that is not a glitch.
    pub fault_ticks: u32,
    /// The shortest way back, s: a reversed curve runs over the time its stage took to reach
    /// the abort's phase, but no faster than this. Default 1.5 s, the library's sitting
    /// duration: the way back first turns the measured forward rate around, and over 0.55 s (an
    /// abort at t_bez 0.37 of sitting with 0.5 s here) that demanded accelerations that
    /// unloaded the chair on the first tick, the plant lifted off and fell (measured,
    /// `--foot-fault right:dropout@0.5+0.2`).
    pub return_min_s: f64,
    /// A descent whose `sitting_point` is at most this high above the seat (where it was at the
    /// motion's seated start) sits straight back down; a higher one first runs the standing
    /// curve back to the lift-off pose. Default 0.05 m, measured on the nominal chair-to-stand
    /// with `--foot-fault right:dropout@T+0.2`: aborted at 2.05 s with the point 5.3 cm up and
    /// rising, it sat straight back down with the torso's pitch acceleration at the comfort
    /// band's edge (-495 deg/s^2), at 2.35 s (12 cm) it fell; the way back through the lift-off
    /// pose is what fails in the campaign, a stand 1 that aborts being one whose CoM could not
    /// reach the feet.
    pub sit_back_drop_m: f64,
}

impl Default for AbortSettings {
    fn default() -> Self {
        AbortSettings {
            enabled: true,
            fallback_ticks: 100,
            lift_off_margin: 0.5,
            user_force_ratio: 2.0,
            user_force_margin_n: 150.0,
            user_force_ticks: 200,
            fault_ticks: 50,
            return_min_s: 1.5,
            sit_back_drop_m: 0.05,
        }
    }
}

impl AbortSettings {
    /// Refuses a setting out of its range: tick counts >= 1, margins finite and >= 0, the ratio
    /// >= 1, the return time > 0.
    pub fn validate(&self) -> Result<(), ControlError> {
        let ticks = [
            (self.fallback_ticks, "abort.fallback_ticks"),
            (self.user_force_ticks, "abort.user_force_ticks"),
            (self.fault_ticks, "abort.fault_ticks"),
        ];
        if let Some(&(_, field)) = ticks.iter().find(|(n, _)| *n == 0) {
            return Err(ControlError::BadSetting { field });
        }
        let ok = |v: f64, lo: f64| v.is_finite() && v >= lo;
        if !ok(self.lift_off_margin, 0.0) {
            return Err(ControlError::BadSetting { field: "abort.lift_off_margin" });
        }
        if !ok(self.user_force_ratio, 1.0) {
            return Err(ControlError::BadSetting { field: "abort.user_force_ratio" });
        }
        if !ok(self.user_force_margin_n, 0.0) {
            return Err(ControlError::BadSetting { field: "abort.user_force_margin_n" });
        }
        if !ok(self.sit_back_drop_m, 0.0) {
            return Err(ControlError::BadSetting { field: "abort.sit_back_drop_m" });
        }
        if !(self.return_min_s.is_finite() && self.return_min_s > 0.0) {
            return Err(ControlError::BadSetting { field: "abort.return_min_s" });
        }
        Ok(())
    }
}

/// Why the controller aborted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AbortReason {
    /// The QP fell back for [`AbortSettings::fallback_ticks`] ticks.
    QpFallback,
    /// The chair was still loaded [`AbortSettings::lift_off_margin`] past the sitting curve's end.
    LiftOffLate,
    /// The expected user force ran far above the plan for [`AbortSettings::user_force_ticks`].
    UserForce,
    /// `step` failed for [`AbortSettings::fault_ticks`] ticks.
    SensorFault,
}

impl AbortReason {
    /// `qp_fallback`, `lift_off_late`, `user_force`, `sensor_fault`.
    pub fn name(self) -> &'static str {
        match self {
            AbortReason::QpFallback => "qp_fallback",
            AbortReason::LiftOffLate => "lift_off_late",
            AbortReason::UserForce => "user_force",
            AbortReason::SensorFault => "sensor_fault",
        }
    }
}

/// What the abort does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AbortMode {
    /// Before lift-off: back to the seat along the reversed sitting curve, then rest there.
    Seated,
    /// After lift-off, the standing set point reachable: the SP controller at the motion's
    /// final standing set point.
    Standing,
    /// After lift-off, the standing set point out of reach: a controlled descent back to the
    /// chair, the standing stage's curve reversed to its start (the lift-off pose), then the
    /// sitting curve reversed onto the seat, and rest there.
    Descent,
}

impl AbortMode {
    /// `seated`, `standing`, `descent`.
    pub fn name(self) -> &'static str {
        match self {
            AbortMode::Seated => "seated",
            AbortMode::Standing => "standing",
            AbortMode::Descent => "descent",
        }
    }
}

/// An abort: why, what it does, when it began and when its planned path ends (s, the motion's
/// clock; the begin time for [`AbortMode::Standing`], which has no path; for
/// [`AbortMode::Descent`] the end of its leg under way, the seat's once it sits back).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Abort {
    /// Why.
    pub reason: AbortReason,
    /// What it does.
    pub mode: AbortMode,
    /// When it began, s.
    pub t: f64,
    /// When its planned path ends, s (a loop waits this long, and a settling time, to judge).
    pub path_end: f64,
}

/// What one tick shows the triggers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TickSigns {
    /// `step` failed this tick.
    pub failed: bool,
    /// The command came from a QP fallback.
    pub fell_back: bool,
    /// t_bez of the sitting stage, when it runs.
    pub sitting_t_bez: Option<f64>,
    /// The QP's user force, N.
    pub zeta: [f64; 3],
    /// The plan's, N.
    pub zeta_plan: [f64; 3],
}

/// The triggers' counters of consecutive ticks.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct AbortMonitor {
    fallbacks: u32,
    forces: u32,
    faults: u32,
}

impl AbortMonitor {
    /// Counts this tick's `signs`; the first trigger that fires, in the order of
    /// [`AbortReason`]'s variants (sensor fault first: nothing else is read on a failed tick).
    pub fn observe(&mut self, s: &AbortSettings, signs: &TickSigns) -> Option<AbortReason> {
        let count = |n: &mut u32, on: bool| *n = if on { n.saturating_add(1) } else { 0 };
        count(&mut self.faults, signs.failed);
        if signs.failed {
            return (s.enabled && self.faults >= s.fault_ticks).then_some(AbortReason::SensorFault);
        }
        count(&mut self.fallbacks, signs.fell_back);
        let norm = |v: &[f64; 3]| crate::sqrt::sqrt(v.iter().map(|x| x * x).sum::<f64>());
        let far = norm(&signs.zeta) > s.user_force_ratio * norm(&signs.zeta_plan) + s.user_force_margin_n;
        count(&mut self.forces, far);
        if !s.enabled {
            None
        } else if self.fallbacks >= s.fallback_ticks {
            Some(AbortReason::QpFallback)
        } else if signs.sitting_t_bez.is_some_and(|p| p >= 1.0 + s.lift_off_margin) {
            Some(AbortReason::LiftOffLate)
        } else if self.forces >= s.user_force_ticks {
            Some(AbortReason::UserForce)
        } else {
            None
        }
    }
}
