//! [`Controller`]: the hybrid supervisor of Fig. 5 (Appendix D) over the domain controllers,
//! the API firmware embeds: `Controller::new` (all allocation), then `step(&Sensors, t)` every
//! tick (no allocation of exo's own, no panic).
//!
//! Stages, from the motion's domains in order:
//! - a domain with guard `chair_fz_zero` is **sitting**; it ends when the chair carries at most
//!   [`ControllerSettings::chair_share_max`] (25 %) of the total weight and t_bez >= 1;
//! - a domain with guard `zmp_in_feet_polygon` (the crouch's standing shift) is **stand 1**; it
//!   ends at t_bez = 1, where the optimisation states its guard (the ZMP inside SP_feet_opt at
//!   the domain's last knot). Its ZMP may be inside that polygon long before: on the library's
//!   high chairs it is from lift-off on, and ending the shift there (the guard as a first
//!   crossing) started the standing extend's Bezier from the shift's first state, a fall on
//!   every crouch cell from 0.67 m;
//! - the last domain (guard `end`) is **stand 2** with the ZMP in the feet polygon; if its own polygon
//!   is SP_both_opt (the chair-to-stand's standing domain) it is first **stand 1** with that
//!   polygon until the ZMP is inside SP_feet_opt, then stand 2 on the same virtual constraints
//!   without resetting t_bez (Appendix D-1);
//! - stand 2 ends at t_bez >= [`ControllerSettings::stop_phase`] (0.95): **stopping**, the SP
//!   controller holding the set point of eq. 35 at the motion's last knot.
//!
//! The QPs keep the ZMP in the real support polygons (SP_both, SP_feet: [`super::support_polygon`]); the
//! switches test the optimisation's shrunk ones, so that a new stage starts with margin.
//!
//! Each new domain's Bezier is re-anchored at its start on the measured state (y(t0) = 0,
//! [`ControllerSettings::reanchor`]); the very first tick starts the first domain so.
//!
//! Each tick the [`super::disturbance`] estimate of the joint torques the controller does not
//! command is updated on the force sensors and the last tick's accelerations, and enters the
//! tracked stage's QP.
//!
//! The chair force is the seat sensor's when fitted, else estimated from the foot sensors as the
//! total weight minus the feet's vertical forces minus the vertical user force the controller
//! last expected (the user's hands carry that much). The ZMP of the switching rules is the one
//! of the controller's last solution (wrenches and user force, [`DomainCommand::zmp`]).
//!
//! Sensors are checked before anything is computed: a NaN or an out-of-range value (a joint more
//! than [`SENSOR_JOINT_MARGIN_RAD`] outside its limits, a rate above [`SENSOR_MAX_RATE`], a force
//! above [`SENSOR_MAX_FORCE_N`] in magnitude) is a typed error, and the command becomes the safe
//! one: the last torques, clamped to the bounds ([`Fallback::Hold`]), with the fault recorded.
//! The [`super::watchdog`] then refuses, the same way, a frame that is stale (its `stamp` too old
//! or out of order) or inconsistent (encoders jumping past their rates, a foot reading nothing
//! while the sitting guard relies on it; that one degrades the guard instead of stopping).
//!
//! When it cannot go on ([`super::abort`]: the QP falling back, the chair not unloaded past the
//! sitting curve's end, the expected user force far above the plan, or `step` failing, each for
//! a stated number of ticks) it aborts, from the next tick whose state is readable: before
//! lift-off the sitting stage runs its curve back to the seat and rests there; after it the SP
//! stage takes the final standing set point where that is reachable (stand 2, the ZMP in the
//! feet polygon), else the standing stage runs its curve back to the lift-off pose and the
//! sitting stage its own back onto the seat. The stage switches stop for good; while aborted, a
//! failed force sensor no longer stops the law (the disturbance estimate is held instead).
#![deny(clippy::indexing_slicing)]

use alloc::boxed::Box;
use alloc::vec::Vec;

use exo_dynamics::{FrameId, Model};
use nalgebra::SVector;

use super::abort::{Abort, AbortMode, AbortMonitor, AbortReason, AbortSettings, TickSigns};
use super::contact_rows::HalfPlanes;
use super::disturbance::{DisturbanceObserver, DisturbanceSettings, ForceReadings};
use super::domain::{DomainCommand, DomainController, DomainSettings, DomainStage, Fallback, SpSettings, Workspace};
use super::elimination::{NC_MAX, NQP, NU, NV, SITTING_POINT};
use super::error::ControlError;
#[cfg(feature = "std")]
use super::literature_fit::fit_outputs;
use super::objectives::Objectives;
use super::sole::SoleCorners;
use super::watchdog::{Frame, Watchdog, WatchdogSettings};
use crate::bezier::Reanchor;
use crate::contact::Contact;
use crate::outputs::{OutputSet, MAX_OUTPUTS};
use crate::plan::{DomainPlan, Guard, Plan, ZmpPolygon};
use crate::qp::QpStatus;

/// How far outside its model limits a joint reading may be before it is refused, rad.
pub const SENSOR_JOINT_MARGIN_RAD: f64 = 0.35;
/// The largest accepted |qdot| entry (rad/s or m/s).
pub const SENSOR_MAX_RATE: f64 = 50.0;
/// The largest accepted |force| of a force sensor, N.
pub const SENSOR_MAX_FORCE_N: f64 = 1e5;

/// Slack on the t_bez thresholds of the switches (1 us of a 1 s domain).
const PHASE_TOLERANCE: f64 = 1e-6;

/// The stage of Fig. 5 a command belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Phase {
    /// Sitting: feet and chair.
    Sitting,
    /// Stand 1: on the feet, the ZMP still allowed in the feet-and-chair polygon.
    Stand1,
    /// Stand 2: on the feet, the ZMP in the feet polygon.
    Stand2,
    /// Stopping: the SP controller at the final set point.
    Stopping,
}

impl Phase {
    /// `sitting`, `stand1`, `stand2`, `stopping`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Sitting => "sitting",
            Phase::Stand1 => "stand1",
            Phase::Stand2 => "stand2",
            Phase::Stopping => "stopping",
        }
    }
}

/// What the controller measures at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Generalised coordinates (18, DESIGN.md order): the base pose from the IMU and the leg
    /// kinematics, the joints from the encoders.
    pub q: [f64; NV],
    /// Their rates.
    pub qdot: [f64; NV],
    /// The four vertical force sensors under each foot, N: `[right, left]`, corners front-left,
    /// front-right, rear-left, rear-right.
    pub foot_forces: [[f64; 4]; 2],
    /// The seat's vertical force, N, when a seat sensor is fitted.
    pub seat_force: Option<f64>,
    /// When the readings were taken, s, on the clock of `step`'s `t` (the sensor bus's time
    /// stamp): the watchdog refuses a frame older than [`WatchdogSettings::max_age_s`].
    pub stamp: f64,
}

/// Settings of a [`Controller`], with documented defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSettings {
    /// The SU domains' settings (gains, alpha, torque bounds, QP); SP takes its alpha, torque
    /// bounds and QP settings from here too.
    pub domain: DomainSettings,
    /// The SP controller's gains, integral and joint look-ahead.
    pub sp: SpSettings,
    /// Sitting ends when the chair carries at most this share of the total weight (and
    /// t_bez >= 1). Default 0.25 (Appendix D).
    pub chair_share_max: f64,
    /// Stand 2 hands over to SP at this t_bez. Default 0.95 (Appendix D).
    pub stop_phase: f64,
    /// How a domain's Bezier is re-anchored at its start.
    pub reanchor: Reanchor,
    /// The outputs the SU stages track (default: the motion's virtual constraints). With the
    /// literature's (eq. 36) their Bezier is fitted to the motion's knots ([`fit_outputs`]); SP
    /// keeps its set point.
    pub objectives: Objectives,
    /// The sensor watchdog's thresholds ([`super::watchdog`]).
    pub watchdog: WatchdogSettings,
    /// The joint-torque disturbance estimate from the force sensors ([`super::disturbance`]).
    pub disturbance: DisturbanceSettings,
    /// The safe abort's triggers ([`super::abort`]).
    pub abort: AbortSettings,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        ControllerSettings {
            domain: DomainSettings::default(),
            sp: SpSettings::default(),
            chair_share_max: 0.25,
            stop_phase: 0.95,
            reanchor: Reanchor::default(),
            objectives: Objectives::default(),
            watchdog: WatchdogSettings::default(),
            disturbance: DisturbanceSettings::default(),
            abort: AbortSettings::default(),
        }
    }
}

/// What one [`Controller::step`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// The time of the tick, s.
    pub t: f64,
    /// Joint torques, N m (joint order): always finite and within the torque bounds.
    pub u: [f64; NU],
    /// The user force the QP solved for, torso axes, N.
    pub zeta: [f64; 3],
    /// The user force the plan expects at this tick: the tracked domain's zeta*(t) of the
    /// motion file (torso axes, N; zero while stopping). What a user following the motion
    /// pushes, published for the loop's user model.
    pub zeta_plan: [f64; 3],
    /// The stage.
    pub phase: Phase,
    /// Index of the motion domain tracked (the number of domains while stopping).
    pub domain: usize,
    /// t_bez of the domain's Bezier (NaN while stopping).
    pub t_bez: f64,
    /// The QP's status (of the last solve tried this tick).
    pub status: QpStatus,
    /// Interior-point iterations this tick.
    pub iterations: u32,
    /// Which line of defence produced the torques.
    pub fallback: Fallback,
    /// Number of outputs of the stage.
    pub ny: usize,
    /// Tracking errors y (ny, zero-padded).
    pub y: [f64; MAX_OUTPUTS],
    /// Their rates (ny, zero-padded).
    pub ydot: [f64; MAX_OUTPUTS],
    /// The contact wrenches of the solution (Gamma order of the stage's contacts, world axes).
    pub gamma: [f64; NC_MAX],
    /// The ZMP of the solution, world x, y, m.
    pub zmp: [f64; 2],
    /// The chair force used by the sitting guard, N (seat sensor or estimate).
    pub chair_force_n: f64,
    /// A fault found this tick: after an error of `step` (sensor or model) the command is the
    /// safe one; with `Ok`, a degradation the controller works around (a dead foot sensor while
    /// sitting: [`super::watchdog`]).
    pub fault: Option<ControlError>,
    /// The abort, once the controller has aborted (it stays for the rest of the run).
    pub abort: Option<Abort>,
}

/// Why a stage ends.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Exit {
    ChairUnloaded,
    ZmpInFeet,
    Phase,
}

struct Stage {
    phase: Phase,
    domain: usize,
    /// Its domain controller's stage, parked (`None` while it runs, in `live`).
    part: Option<Box<DomainStage>>,
    exit: Exit,
    /// Continues the previous stage's Bezier (same domain, another polygon).
    continues: bool,
}

/// What [`Controller::new`] builds before the `Controller` itself: its stages, the live domain
/// controller and the parked SP stage.
struct Parts {
    stages: Vec<Stage>,
    live: DomainController,
    sp: Box<DomainStage>,
}

/// The hybrid controller of a motion (module docs).
pub struct Controller {
    settings: ControllerSettings,
    stages: Vec<Stage>,
    /// The SP stage, parked until stopping.
    sp: Option<Box<DomainStage>>,
    /// The domain controller running the current stage; the stages share its workspace and
    /// (embedded backend) its solvers, so one stage's buffers are in memory at a time.
    live: DomainController,
    /// Current stage; `stages.len()` is stopping.
    stage: usize,
    started: bool,
    weight: f64,
    feet: HalfPlanes,
    /// The `sitting_point` frame and its height at the motion's seated start (the seat), m: a
    /// descent from near the seat sits straight back down (module docs).
    sitting_point: FrameId,
    seat_height: f64,
    joint_limits: [(f64, f64); NU],
    torque_max: [f64; NU],
    watchdog: Watchdog,
    observer: DisturbanceObserver,
    /// The last tick's time, rates and expected accelerations (the observer's innovation).
    last_motion: Option<(f64, SVector<f64, NV>, SVector<f64, NV>)>,
    command: Command,
    monitor: AbortMonitor,
    /// An abort decided, waiting for a tick whose state is readable to begin.
    pending: Option<AbortReason>,
    abort: Option<Abort>,
}

impl core::fmt::Debug for Controller {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Controller").field("stage", &self.stage).field("command", &self.command).finish_non_exhaustive()
    }
}

impl Controller {
    /// The controller of the motion `plan` on `model` (the controller's model of the exo-system;
    /// it should be the motion's: `Motion::check_urdf` on the host). Builds every domain's QP
    /// and the SP QP (all allocation happens here).
    pub fn new(model: &Model, plan: &Plan, settings: &ControllerSettings) -> Result<Controller, ControlError> {
        Self::new_boxed(model, plan, settings).map(|c| *c)
    }

    /// [`Controller::new`] on the heap: the stages are built first, then the `Controller` (kB)
    /// straight into its box, so no `Controller` or `Result` of one is on the stack while the
    /// stages' set-up runs (construction's stack is part of a firmware's RAM).
    pub fn new_boxed(
        model: &Model,
        plan: &Plan,
        settings: &ControllerSettings,
    ) -> Result<Box<Controller>, ControlError> {
        if !(settings.chair_share_max.is_finite() && (0.0..=1.0).contains(&settings.chair_share_max)) {
            return Err(ControlError::BadSetting { field: "chair_share_max" });
        }
        if !(settings.stop_phase.is_finite() && settings.stop_phase > 0.0 && settings.stop_phase <= 1.0) {
            return Err(ControlError::BadSetting { field: "stop_phase" });
        }
        settings.watchdog.validate()?;
        settings.abort.validate()?;
        let parts = Self::stages(model, plan, settings)?;
        Self::finish(parts, model, plan, settings)
    }

    /// The stages of [`Controller::new`], each domain's controller built and parked on the live
    /// one, the SP stage last.
    fn stages(model: &Model, plan: &Plan, settings: &ControllerSettings) -> Result<Parts, ControlError> {
        let last = plan.domains.last().ok_or(ControlError::NoKnots)?;
        let target = last.knots.last().ok_or(ControlError::NoKnots)?;
        let ds = &settings.domain;
        let su = |ws: &mut Workspace, d: &DomainPlan, polygon: Option<ZmpPolygon>| match settings
            .objectives
            .literature_set()
        {
            None => {
                let outputs = OutputSet::VirtualConstraints(d.virtual_constraints.clone());
                DomainStage::su(ws, model, d, plan, polygon, outputs, d.bezier.clone(), ds)
            }
            #[cfg(feature = "std")]
            Some(set) => {
                let bezier = fit_outputs(model, d, &set)?;
                DomainStage::su(ws, model, d, plan, polygon, set, bezier, ds)
            }
            // The literature fit is std's (its module docs).
            #[cfg(not(feature = "std"))]
            Some(_) => Err(ControlError::BadSetting { field: "objectives: the literature fit needs std" }),
        };
        // One stage a domain, and one more where the last domain splits (Appendix D-1): what each
        // is, then its domain controller's stage, the first live, the others parked on its
        // workspace.
        let mut specs: Vec<(Phase, usize, Option<ZmpPolygon>, Exit, bool)> = Vec::with_capacity(plan.domains.len() + 1);
        for (i, d) in plan.domains.iter().enumerate() {
            let is_last = i + 1 == plan.domains.len();
            match d.guard {
                Guard::ChairFzZero => specs.push((Phase::Sitting, i, None, Exit::ChairUnloaded, false)),
                Guard::ZmpInFeetPolygon => specs.push((Phase::Stand1, i, None, Exit::ZmpInFeet, false)),
                Guard::End => {
                    if !is_last {
                        return Err(ControlError::Contacts {
                            problem: "only the last domain may end with guard `end`",
                        });
                    }
                    let split = d.zmp_polygon == ZmpPolygon::SpBothOpt;
                    if split {
                        specs.push((Phase::Stand1, i, Some(ZmpPolygon::SpBothOpt), Exit::ZmpInFeet, false));
                    }
                    specs.push((Phase::Stand2, i, Some(ZmpPolygon::SpFeetOpt), Exit::Phase, split));
                }
            }
        }
        let mut live: Option<DomainController> = None;
        let mut stages = Vec::with_capacity(specs.len());
        for &(phase, i, polygon, exit, continues) in &specs {
            let d = plan.domains.get(i).ok_or(ControlError::NoKnots)?;
            let part = match live.as_mut() {
                None => {
                    live = Some(DomainController::first_stage(model, &d.contacts, |ws| su(ws, d, polygon), ds)?);
                    None
                }
                Some(dc) => Some(dc.park(|ws| su(ws, d, polygon), ds)?),
            };
            stages.push(Stage { phase, domain: i, part, exit, continues });
        }
        if stages.last().map(|s| s.exit) != Some(Exit::Phase) {
            return Err(ControlError::Contacts { problem: "the motion's last domain must have guard `end`" });
        }
        let mut live = live.ok_or(ControlError::NoKnots)?;
        // SP is ours in every configuration: a baseline changes the transient stages only.
        let sp_settings = DomainSettings { contact_constraints: true, soft_outputs: false, ..*ds };
        let sp =
            live.park(|ws| DomainStage::sp(ws, model, plan, &target.q, &sp_settings, &settings.sp), &sp_settings)?;
        live.activate();
        Ok(Parts { stages, live, sp })
    }

    /// The `Controller` of the built `parts`, boxed. Not inlined: its frame (the value, kB) is
    /// not on the stack while the stages are built.
    #[inline(never)]
    fn finish(
        parts: Parts,
        model: &Model,
        plan: &Plan,
        settings: &ControllerSettings,
    ) -> Result<Box<Controller>, ControlError> {
        let Parts { stages, mut live, sp } = parts;
        let ds = &settings.domain;
        let feet = HalfPlanes::from_polygon(plan.support_polygons.zmp(ZmpPolygon::SpFeetOpt))?;
        let sitting_point = model.frame_id(SITTING_POINT).ok_or(ControlError::MissingFrame { name: SITTING_POINT })?;
        let seat = plan.domains.first().and_then(|d| d.knots.first()).ok_or(ControlError::NoKnots)?;
        let seat_height = live.frame_height(&seat.q, sitting_point)?;
        let mut joint_limits = [(0.0, 0.0); NU];
        for (j, l) in joint_limits.iter_mut().enumerate() {
            let lim = model.limits(6 + j).ok_or(ControlError::ModelDof { got: model.nv() })?;
            *l = (lim.lower, lim.upper);
        }
        let weight = model.total_mass() * model.gravity().norm();
        let command = Command {
            t: 0.0,
            u: [0.0; NU],
            zeta: [0.0; 3],
            zeta_plan: [0.0; 3],
            phase: Phase::Sitting,
            domain: 0,
            t_bez: 0.0,
            status: QpStatus::Unsolved,
            iterations: 0,
            fallback: Fallback::None,
            ny: 0,
            y: [0.0; MAX_OUTPUTS],
            ydot: [0.0; MAX_OUTPUTS],
            gamma: [0.0; NC_MAX],
            zmp: [f64::NAN; 2],
            chair_force_n: f64::NAN,
            fault: None,
            abort: None,
        };
        Ok(Box::new(Controller {
            settings: *settings,
            stages,
            sp: Some(sp),
            live,
            stage: 0,
            started: false,
            weight,
            feet,
            sitting_point,
            seat_height,
            joint_limits,
            torque_max: ds.torque_max_nm,
            watchdog: Watchdog::new(settings.watchdog),
            observer: DisturbanceObserver::new(
                settings.disturbance,
                [
                    SoleCorners::from_model(model, Contact::RightFoot)?,
                    SoleCorners::from_model(model, Contact::LeftFoot)?,
                ],
            )?,
            last_motion: None,
            command,
            monitor: AbortMonitor::default(),
            pending: None,
            abort: None,
        }))
    }

    /// One tick at time `t` (s, the motion's clock: the first tick starts the first domain).
    /// On a sensor fault, or a failure of the model terms at the state: the error, and
    /// [`Controller::command`] is the safe command (last torques, clamped; `fault` set); a
    /// lasting failure aborts (module docs). Allocation-free (but for Clarabel's own allocation
    /// in a solve) and panic-free.
    pub fn step(&mut self, sensors: &Sensors, t: f64) -> Result<&Command, ControlError> {
        let done = self.tick(sensors, t);
        if let Err(e) = done {
            // Every failure, the re-anchoring of a stage's start included, gives the safe
            // command (issue 8's property tests found a start that did not).
            self.safe_command(t, e);
        }
        self.command.zeta_plan = match self.command.phase {
            Phase::Stopping => [0.0; 3],
            _ => self.active().feedforward(t).1,
        };
        self.watch(done.is_err());
        self.command.abort = self.abort;
        done.map(|()| &self.command)
    }

    /// Counts this tick's command against the abort triggers; the first that fires is pending.
    fn watch(&mut self, failed: bool) {
        if self.abort.is_some() || self.pending.is_some() {
            return;
        }
        let c = &self.command;
        let signs = TickSigns {
            failed,
            fell_back: c.fallback != Fallback::None,
            sitting_t_bez: (c.phase == Phase::Sitting).then_some(c.t_bez),
            zeta: c.zeta,
            zeta_plan: c.zeta_plan,
        };
        self.pending = self.monitor.observe(&self.settings.abort, &signs);
    }

    /// Begins the pending abort at t on (q, qdot) (module docs); nothing when none is pending.
    /// On an error (a re-anchoring that fails) it stays pending.
    fn begin_abort(&mut self, t: f64, q: &[f64], qdot: &[f64]) -> Result<(), ControlError> {
        let Some(reason) = self.pending else { return Ok(()) };
        let back = self.settings.abort.return_min_s;
        let z = self.command.zmp;
        let zmp_in_feet = z.iter().all(|v| v.is_finite()) && self.feet.violation(z) <= 0.0;
        let abort = match self.phase() {
            Phase::Sitting => {
                let path_end = self.live.reverse(t, q, qdot, self.settings.reanchor, back)?;
                Abort { reason, mode: AbortMode::Seated, t, path_end }
            }
            Phase::Stopping => Abort { reason, mode: AbortMode::Standing, t, path_end: t },
            Phase::Stand2 if zmp_in_feet => {
                self.switch_to(self.stages.len(), t, q, qdot)?;
                Abort { reason, mode: AbortMode::Standing, t, path_end: t }
            }
            Phase::Stand1 | Phase::Stand2 => {
                self.back_to_both_polygon()?;
                let drop = self.live.frame_height(q, self.sitting_point)? - self.seat_height;
                let path_end = if drop <= self.settings.abort.sit_back_drop_m {
                    self.sit_down(t, q, qdot)?
                } else {
                    self.live.reverse(t, q, qdot, self.settings.reanchor, back)?
                };
                Abort { reason, mode: AbortMode::Descent, t, path_end }
            }
        };
        self.abort = Some(abort);
        self.pending = None;
        Ok(())
    }

    /// A descent from the chair-to-stand's stand 2 runs on its stand 1 (the same curve, the ZMP
    /// allowed over the chair's footprint again: stand 2's feet polygon is what the descent
    /// cannot keep, the CoM being behind the feet): the live stage switches back to the one it
    /// continues. Nothing for a stage that continues none; on an error the stage stays.
    fn back_to_both_polygon(&mut self) -> Result<(), ControlError> {
        let Some(prev) = self.stage.checked_sub(1).filter(|_| self.stages.get(self.stage).is_some_and(|s| s.continues))
        else {
            return Ok(());
        };
        let Some(mut part) = self.stages.get_mut(prev).and_then(|s| s.part.take()) else { return Ok(()) };
        if let Err(e) = self.live.continue_parked(&mut part) {
            if let Some(s) = self.stages.get_mut(prev) {
                s.part = Some(part);
            }
            return Err(e);
        }
        let (old, switched) = self.live.switch(part, true);
        if let Some(s) = self.stages.get_mut(self.stage) {
            s.part = Some(old);
        }
        self.stage = prev;
        switched
    }

    /// The descent's second leg: once the standing stage's way back has ended, the sitting
    /// stage runs its curve back onto the seat ([`Controller::sit_down`]). Nothing otherwise;
    /// on an error the descent stays on its first leg.
    fn sit_back(&mut self, t: f64, q: &[f64], qdot: &[f64]) -> Result<(), ControlError> {
        let Some(mut abort) = self.abort.filter(|a| a.mode == AbortMode::Descent) else { return Ok(()) };
        if self.stage == 0 || self.live.phase(t).is_none_or(|p| p + PHASE_TOLERANCE < 1.0) {
            return Ok(());
        }
        abort.path_end = self.sit_down(t, q, qdot)?;
        self.abort = Some(abort);
        Ok(())
    }

    /// The sitting stage (parked) takes over at `t` and runs its curve back from its end onto
    /// the seat, re-anchored on (q, qdot). Returns when that ends, s; nothing changes on an
    /// error (or when there is no parked sitting stage: `t`).
    fn sit_down(&mut self, t: f64, q: &[f64], qdot: &[f64]) -> Result<f64, ControlError> {
        if self.stage == 0 {
            return Ok(t);
        }
        let Some(mut part) = self.stages.first_mut().and_then(|s| s.part.take()) else { return Ok(t) };
        let (u, zeta) = (self.command.u, self.command.zeta);
        let back = self.settings.abort.return_min_s;
        let path_end = match self.live.reverse_parked(&mut part, t, q, qdot, self.settings.reanchor, back) {
            Ok(end) => end,
            Err(e) => {
                if let Some(s) = self.stages.first_mut() {
                    s.part = Some(part);
                }
                return Err(e);
            }
        };
        let (old, switched) = self.live.switch(part, false);
        if let Some(s) = self.stages.get_mut(self.stage) {
            s.part = Some(old);
        }
        self.stage = 0;
        self.live.set_last_command(&u, &zeta);
        switched.map(|()| path_end)
    }

    /// Whether the controller has aborted or will at its next readable tick.
    fn aborting(&self) -> bool {
        self.abort.is_some() || self.pending.is_some()
    }

    /// The tick of [`Controller::step`]; on success `self.command` is its command.
    fn tick(&mut self, sensors: &Sensors, t: f64) -> Result<(), ControlError> {
        self.check_state(sensors, t)?;
        // While aborting, a failed force sensor is worked around (module docs).
        let force_fault = match self.check_forces(sensors) {
            Err(e) if self.aborting() => Some(e),
            other => {
                other?;
                None
            }
        };
        let sitting_on_feet = sensors.seat_force.is_none() && self.phase() == Phase::Sitting;
        let frame = Frame {
            stamp: sensors.stamp,
            q: &sensors.q,
            qdot: &sensors.qdot,
            foot_forces: if force_fault.is_some() { &[[0.0; 4]; 2] } else { &sensors.foot_forces },
            // The solution's feet Fz (Gamma: right foot 0..6, left 6..12, world z at 2).
            expected_feet_fz: (sitting_on_feet && self.started && force_fault.is_none())
                .then(|| feet_fz(&self.command.gamma)),
        };
        let degraded = self.watchdog.check(&frame, t)?;
        let (q, qdot) = (&sensors.q, &sensors.qdot);
        if !self.started {
            if self.stage < self.stages.len() {
                self.live.start(t, q, qdot, self.settings.reanchor)?;
            }
            self.started = true;
        }
        self.begin_abort(t, q, qdot)?;
        self.sit_back(t, q, qdot)?;
        // A dead foot: the guard takes the chair force of the last solution (watchdog docs).
        let chair = match (degraded, force_fault) {
            (None, None) => self.chair_force(sensors),
            _ => self.command.gamma.get(14).copied().unwrap_or(f64::NAN),
        };
        if self.abort.is_none() && self.stage < self.stages.len() && self.exit_reached(t, chair) {
            self.switch_to(self.stage + 1, t, q, qdot)?;
        }
        let (phase, domain) = match self.stages.get(self.stage) {
            Some(s) => (s.phase, s.domain),
            None => (Phase::Stopping, self.stages.len()),
        };
        let dc = &mut self.live;
        let t_bez = dc.phase(t).unwrap_or(f64::NAN);
        let ny = dc.ny();
        let (u, zeta) = (&self.command.u, &self.command.zeta);
        let last = SVector::<f64, NQP>::from_iterator(u.iter().chain(zeta).copied());
        let qdot_now = SVector::<f64, NV>::from_column_slice(qdot);
        let innovation = self.last_motion.and_then(|(t0, v0, a0)| {
            let dt = t - t0;
            (dt > 0.0 && dt.is_finite()).then(|| (qdot_now - v0) / dt - a0)
        });
        let readings = ForceReadings {
            foot_forces: &sensors.foot_forces,
            seat_force: sensors.seat_force,
            last_command: &last,
            acceleration_innovation: innovation.as_ref(),
        };
        self.last_motion = None;
        // A model failure at this state (a singular D, say) gives the safe command too.
        let readings = force_fault.is_none().then_some(&readings);
        let d = *dc.step_observed(t, q, qdot, &mut self.observer, readings)?;
        if d.fallback != Fallback::Hold {
            self.last_motion = Some((t, qdot_now, *dc.expected_qddot()));
        }
        self.command = command_of(&d, t, phase, domain, t_bez, ny, chair);
        self.command.fault = force_fault.or(degraded);
        Ok(())
    }

    /// The last command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    /// The current stage.
    pub fn phase(&self) -> Phase {
        self.stages.get(self.stage).map_or(Phase::Stopping, |s| s.phase)
    }

    /// The total weight the chair estimate uses (the controller model's), N.
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// The joint-torque disturbance the controller estimates and compensates, N m (joint order).
    pub fn disturbance_estimate(&self) -> &[f64; NU] {
        self.observer.estimate()
    }

    /// The domain controller of the current stage.
    pub fn active(&self) -> &DomainController {
        &self.live
    }

    fn chair_force(&self, s: &Sensors) -> f64 {
        if let Some(f) = s.seat_force {
            return f;
        }
        let feet: f64 = s.foot_forces.iter().flatten().sum();
        // The user force the controller last expected, world z (R row 2 times zeta).
        let zeta_z =
            self.active().elimination().torso_rotation().row(2).dot(&nalgebra::RowVector3::from(self.command.zeta));
        self.weight - feet - zeta_z
    }

    fn exit_reached(&self, t: f64, chair: f64) -> bool {
        let Some(s) = self.stages.get(self.stage) else { return false };
        // t_bez is (t - t0) / T in floating point: a tick at the domain's nominal end may land a
        // rounding error short of 1.
        let phase = self.live.phase(t).unwrap_or(0.0) + PHASE_TOLERANCE;
        match s.exit {
            Exit::ChairUnloaded => chair <= self.settings.chair_share_max * self.weight && phase >= 1.0,
            // The chair-to-stand's stand 1 (the next stage continues its Bezier) ends on the
            // ZMP alone; the crouch's shift at its Bezier's end (module docs).
            Exit::ZmpInFeet if self.next_continues() => {
                let z = self.command.zmp;
                z.iter().all(|v| v.is_finite()) && self.feet.violation(z) <= 0.0
            }
            Exit::ZmpInFeet => phase >= 1.0,
            Exit::Phase => phase >= self.settings.stop_phase,
        }
    }

    /// Whether the next stage continues this one's Bezier (the chair-to-stand's stand 2).
    fn next_continues(&self) -> bool {
        self.stages.get(self.stage + 1).is_some_and(|s| s.continues)
    }

    /// Moves to stage `next` (`stages.len()`: stopping, the SP stage) at t: re-anchors (or
    /// continues) its Bezier, switches the live domain controller to it, seeds its last output.
    /// When the re-anchoring fails the stage stays (as it was).
    fn switch_to(&mut self, next: usize, t: f64, q: &[f64], qdot: &[f64]) -> Result<(), ControlError> {
        let (u, zeta) = (self.command.u, self.command.zeta);
        let continues = self.stages.get(next).is_some_and(|s| s.continues);
        let slot = match self.stages.get_mut(next) {
            Some(s) => &mut s.part,
            None => &mut self.sp,
        };
        let Some(mut part) = slot.take() else { return Ok(()) };
        let started = if continues {
            self.live.continue_parked(&mut part)
        } else {
            self.live.start_parked(&mut part, t, q, qdot, self.settings.reanchor)
        };
        if let Err(e) = started {
            *slot = Some(part);
            return Err(e);
        }
        let (old, switched) = self.live.switch(part, continues);
        if let Some(s) = self.stages.get_mut(self.stage) {
            s.part = Some(old);
        }
        self.stage = next;
        self.live.set_last_command(&u, &zeta);
        switched
    }

    /// The state's checks: t, q, qdot, the stamp (module docs).
    fn check_state(&self, s: &Sensors, t: f64) -> Result<(), ControlError> {
        if !t.is_finite() {
            return Err(ControlError::NonFinite { arg: "t", index: 0 });
        }
        let finite = |arg: &'static str, x: &[f64]| match x.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(ControlError::NonFinite { arg, index }),
            None => Ok(()),
        };
        finite("q", &s.q)?;
        finite("qdot", &s.qdot)?;
        finite("stamp", &[s.stamp])?;
        for (j, (&(lo, hi), &v)) in self.joint_limits.iter().zip(s.q.iter().skip(6)).enumerate() {
            if v < lo - SENSOR_JOINT_MARGIN_RAD || v > hi + SENSOR_JOINT_MARGIN_RAD {
                return Err(ControlError::SensorOutOfRange { arg: "q", index: 6 + j, value: v });
            }
        }
        if let Some((index, &value)) = s.qdot.iter().enumerate().find(|(_, v)| v.abs() > SENSOR_MAX_RATE) {
            return Err(ControlError::SensorOutOfRange { arg: "qdot", index, value });
        }
        Ok(())
    }

    /// The force sensors' checks (module docs).
    fn check_forces(&self, s: &Sensors) -> Result<(), ControlError> {
        if let Some(index) = s.foot_forces.as_flattened().iter().position(|v| !v.is_finite()) {
            return Err(ControlError::NonFinite { arg: "foot_forces", index });
        }
        if s.seat_force.is_some_and(|f| !f.is_finite()) {
            return Err(ControlError::NonFinite { arg: "seat_force", index: 0 });
        }
        let forces = s.foot_forces.as_flattened().iter().chain(s.seat_force.as_ref());
        if let Some((index, &value)) = forces.enumerate().find(|(_, v)| v.abs() > SENSOR_MAX_FORCE_N) {
            return Err(ControlError::SensorOutOfRange { arg: "foot_forces", index, value });
        }
        Ok(())
    }

    /// The last torques clamped to the bounds, the fault recorded.
    fn safe_command(&mut self, t: f64, fault: ControlError) {
        let c = &mut self.command;
        c.t = if t.is_finite() { t } else { c.t };
        for (u, &m) in c.u.iter_mut().zip(&self.torque_max) {
            *u = if u.is_finite() { u.clamp(-m, m) } else { 0.0 };
        }
        if !c.zeta.iter().all(|v| v.is_finite()) {
            c.zeta = [0.0; 3];
        }
        c.fallback = Fallback::Hold;
        c.iterations = 0;
        c.fault = Some(fault);
    }
}

/// The feet's vertical forces of a solution's wrenches (Gamma: right foot 0..6, left 6..12,
/// world z at offset 2).
fn feet_fz(gamma: &[f64; NC_MAX]) -> [f64; 2] {
    let fz = |k: usize| gamma.get(6 * k + 2).copied().unwrap_or(0.0);
    [fz(0), fz(1)]
}

fn command_of(d: &DomainCommand, t: f64, phase: Phase, domain: usize, t_bez: f64, ny: usize, chair: f64) -> Command {
    Command {
        t,
        u: d.u,
        zeta: d.zeta,
        zeta_plan: [0.0; 3],
        phase,
        domain,
        t_bez,
        status: d.status,
        iterations: d.iterations,
        fallback: d.fallback,
        ny,
        y: d.y,
        ydot: d.ydot,
        gamma: d.gamma,
        zmp: d.zmp,
        chair_force_n: chair,
        fault: None,
        abort: None,
    }
}
