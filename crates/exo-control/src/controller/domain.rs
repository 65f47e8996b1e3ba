//! [`DomainController`]: the QP I/O controller of one domain, SU (Section VI-A, eq. 33-34) or
//! SP (Section VI-B, eq. 44).
//!
//! ```text
//! SU: minimise ||u - u*(t)||^2 + alpha ||zeta - zeta*(t)||^2                   (eq. 34)
//! SP: minimise ||u||^2         + alpha ||zeta||^2                              (eq. 44)
//! over       x = [u (12); zeta (3)]   (zeta in torso axes, at the torso top)
//! subject to J_h (a0 + Ax x) + Jdot_h qdot = Y                                 (eq. 33, ny rows)
//!            S (G0 + Gx x) + W R zeta <= 0   (Fz >= 0, friction, torsion, ZMP; contact_rows)
//!            SP only: q_lo <= q + dt qdot + dt^2/2 (a0 + Ax x) <= q_hi  (joints, at t + dt)
//!            -u_max <= u <= u_max            (Table 8 maximum)
//!            0 <= (R zeta)_x, (R zeta)_z <= m_user g,  |(R zeta)_y| <= zeta_lateral_max
//! ```
//!
//! with Gamma(x) = G0 + Gx x and qddot(x) = a0 + Ax x from [`ContactElimination`]. Clarabel
//! solves it with the equality rows eliminated (ny torques solved for; `reduction`), the cost
//! multiplied by [`DomainSettings::cost_scale`].
//!
//! - SU: y = h0(q) - h_d(t) with the motion's virtual constraints and Bezier fit,
//!   Y = d2h_d - Kd ydot - Kp y (eq. 17-19). u*, zeta* (torso axes, the knots' `zeta_torso`) are
//!   linear in t between the domain's knots (the files' `feedforward_interpolation`), held
//!   beyond its first and last knot.
//! - SP: the set-point outputs of eq. 35 (CoM x, CoM y, mean knee, half knee difference, torso
//!   pitch, torso yaw) held at their values in a target posture (the motion's last knot),
//!   Y = -Kd ydot - Kp y - Ki integral(y) with the integral on the mean knee only (Section VI-B;
//!   clamped to +-[`SpSettings::integral_max`], anti-windup).
//!
//! The user-force bounds are Table 10's in the spatial (world) frame as the optimisation states
//! them (y component zero, x and z between 0 and the user's weight); the zero y component is
//! relaxed to a small band ([`DomainSettings::zeta_lateral_max_n`], default 1 N) so that no two
//! inequality rows pinch the feasible set to a face (an interior-point method needs an
//! interior). alpha defaults to 100 ([`DomainSettings::alpha`]).
//!
//! # Fallbacks
//! When the QP is not solved (infeasible, out of iterations, numerical trouble), in order:
//! 1. [`Fallback::LastOutput`]: the paper's (Section VI-A): re-solve with u*, zeta* replaced by
//!    the last command's u, zeta (SP: the cost's zero reference likewise).
//! 2. [`Fallback::SoftEquality`]: a second QP, built at construction with the same inequality
//!    rows and no equality rows, whose cost adds `soft_equality_weight |A_eq x - b_eq|^2`: the
//!    output dynamics become a heavily weighted wish, the contact and torque rows stay hard.
//! 3. [`Fallback::Hold`]: the last command's u, zeta, clamped to the torque bounds: finite and
//!    within limits whatever happened.
//!
//! The command reports which one was used. Everything is allocated in the constructors; a tick
//! allocates nothing of exo's own (Clarabel's `solve` makes one allocation, see [`crate::qp`])
//! and never panics.
//!
//! The parts: [`settings`], what a tick returns ([`command`]), what SU and SP regulate to
//! ([`reference`]: every difference between the laws' outputs and costs), the QP's values
//! ([`assembly`]); here the controller: set-up, the solve with its fallbacks, re-anchoring.

mod assembly;
mod command;
mod reference;
mod settings;
mod solvers;
mod workspace;

pub use command::{DomainCommand, Fallback, Law};
pub use settings::{DomainSettings, SpSettings, TABLE8_TORQUE_MAX_NM};

use alloc::boxed::Box;

use nalgebra::{SVector, Vector3};

use super::contact_rows::{zmp, ContactRows};
use super::disturbance::{DisturbanceObserver, ForceReadings};
use super::elimination::{ContactElimination, NQP, NU, NV};
use super::error::{check_finite, ControlError};
use super::reduction::Reduction;
use crate::bezier::{BezierOutputs, Reanchor};
use crate::contact::Contact;
use crate::outputs::{OutputSet, OutputTerms, MAX_OUTPUTS};
use crate::plan::{DomainPlan, Plan, PlanKnot, SupportPolygons, ZmpPolygon};
use crate::qp::{QpBackend, QpError, QpPattern, QpSolver, QpStatus};
use assembly::{Assembly, Setup};
use exo_dynamics::{frame_placement, FrameId, Model};
use reference::Reference;
use solvers::Solvers;
pub(crate) use workspace::Workspace;

/// The QP I/O controller of one domain: built once ([`DomainController::su`] or
/// [`DomainController::sp`], all allocation), then [`DomainController::step`] every tick (no
/// allocation of exo's own, no panic).
///
/// `t` is the motion's time (an SU domain's Bezier runs over its own start and duration).
///
/// Its parts: the stage (law, reference, QP shape: [`DomainStage`]) and what a tick writes (the
/// model, the elimination, the QP's values and solvers). The supervisor runs the stages of a
/// motion on one controller, switching the stage ([`DomainController::switch`]).
pub struct DomainController {
    stage: Box<DomainStage>,
    ws: Box<Workspace>,
    solvers: Solvers,
    command: DomainCommand,
    qddot: SVector<f64, NV>,
}

/// One stage of a motion: its law and its QP (all but what a tick writes, which the live
/// [`DomainController`] holds), parked while another stage runs.
pub(crate) struct DomainStage {
    law: Law,
    asm: Assembly,
    /// [`DomainSettings::soft_outputs`]: the soft-equality QP is the law.
    soft_outputs: bool,
    /// Its own solvers while parked, on a backend that cannot retarget one (Clarabel); `None`
    /// on the embedded backend, whose live solvers are retargeted at each switch.
    solvers: Option<Solvers>,
}

impl core::fmt::Debug for DomainController {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let asm = &self.stage.asm;
        f.debug_struct("DomainController")
            .field("law", &self.stage.law)
            .field("ny", &asm.ny)
            .field("nc", &self.ws.elim.nc())
            .field("m_in", &self.ws.pattern.m_in())
            .field("command", &self.command)
            .finish_non_exhaustive()
    }
}

/// The checks of an SU stage before anything is built: its first knot.
fn check_su<'d>(
    model: &Model,
    domain: &'d DomainPlan,
    outputs: &OutputSet,
    bezier: &BezierOutputs,
) -> Result<&'d PlanKnot, ControlError> {
    let first = domain.knots.first().ok_or(ControlError::NoKnots)?;
    if bezier.ny() != outputs.ny() {
        return Err(ControlError::Outputs(crate::outputs::OutputError::OutputsDiffer {
            arg: "bezier",
            expected: outputs.ny(),
            got: bezier.ny(),
        }));
    }
    if outputs.uses_model() {
        outputs.check_model(model)?;
    }
    Ok(first)
}

impl DomainStage {
    /// The SU stage of [`DomainController::su_with_outputs`], built on `ws` (left at its set-up
    /// state).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn su(
        ws: &mut Workspace,
        model: &Model,
        domain: &DomainPlan,
        plan: &Plan,
        polygon: Option<ZmpPolygon>,
        outputs: OutputSet,
        bezier: BezierOutputs,
        settings: &DomainSettings,
    ) -> Result<Box<DomainStage>, ControlError> {
        let first = check_su(model, domain, &outputs, &bezier)?;
        let reference = Reference::bezier(outputs, bezier, &domain.knots);
        let polygon = support_polygon(&plan.support_polygons, polygon.unwrap_or(domain.zmp_polygon));
        let start = (first.t, &first.q[..], &first.qdot[..]);
        let setup = Setup { law: Law::Su, model, contacts: &domain.contacts, polygon, plan, settings, start };
        Self::build(&setup, reference, ws)
    }

    /// The SP stage of [`DomainController::sp`], built on `ws` (left at its set-up state).
    pub(crate) fn sp(
        ws: &mut Workspace,
        model: &Model,
        plan: &Plan,
        target_q: &[f64],
        settings: &DomainSettings,
        sp: &SpSettings,
    ) -> Result<Box<DomainStage>, ControlError> {
        check_finite("target_q", target_q, NV)?;
        sp.validate()?;
        let reference = Reference::set_point(model, ws.elim.data_mut(), target_q, sp)?;
        let polygon = support_polygon(&plan.support_polygons, ZmpPolygon::SpFeetOpt);
        let settings = DomainSettings { gains: sp.gains, ..*settings };
        let start = (0.0, target_q, &[0.0; NV][..]);
        let setup = Setup { law: Law::Sp, model, contacts: &SP_CONTACTS, polygon, plan, settings: &settings, start };
        Self::build(&setup, reference, ws)
    }

    fn build(setup: &Setup<'_>, reference: Reference, ws: &mut Workspace) -> Result<Box<DomainStage>, ControlError> {
        let mut stage = Self::boxed(setup, reference, ws)?;
        stage.asm.set_up(setup, ws)?;
        Ok(stage)
    }

    /// The stage of [`Assembly::new`], boxed. Not inlined: its frame (the value and its
    /// `Result`, kB) is gone before the set-up's assembly runs, so construction's stack stays
    /// within a tick's.
    #[inline(never)]
    fn boxed(setup: &Setup<'_>, reference: Reference, ws: &mut Workspace) -> Result<Box<DomainStage>, ControlError> {
        let asm = Assembly::new(setup, reference, ws)?;
        let soft_outputs = setup.settings.soft_outputs;
        Ok(Box::new(DomainStage { law: setup.law, asm, soft_outputs, solvers: None }))
    }

    /// The phase t_bez of an SU stage at `t` (eq. 45); `None` for SP.
    pub(crate) fn phase(&self, t: f64) -> Option<f64> {
        self.asm.reference.phase(t)
    }
}

/// SP's contacts: both feet.
const SP_CONTACTS: [Contact; 2] = [Contact::RightFoot, Contact::LeftFoot];

impl DomainController {
    /// The SU controller of `domain` (its contacts, virtual constraints, Bezier fit and knots) of
    /// the motion `plan` (friction, support polygons, user mass) on `model` (the 18-coordinate exo
    /// model; cloned), keeping the ZMP in the support polygon of `polygon` (the domain's own when
    /// `None`; see [`support_polygon`]). The QP is set up on the domain's first knot.
    pub fn su(
        model: &Model,
        domain: &DomainPlan,
        plan: &Plan,
        polygon: Option<ZmpPolygon>,
        settings: &DomainSettings,
    ) -> Result<DomainController, ControlError> {
        let outputs = OutputSet::VirtualConstraints(domain.virtual_constraints.clone());
        Self::su_with_outputs(model, domain, plan, polygon, outputs, domain.bezier.clone(), settings)
    }

    /// As [`DomainController::su`] with other outputs and their desired evolution: the outputs
    /// are data, so the literature baselines of eq. 36 ([`OutputSet::Literature1`],
    /// [`OutputSet::Literature2`]) plug into the same QP (their Bezier, e.g. fitted to the
    /// domain's knots, is the caller's).
    pub fn su_with_outputs(
        model: &Model,
        domain: &DomainPlan,
        plan: &Plan,
        polygon: Option<ZmpPolygon>,
        outputs: OutputSet,
        bezier: BezierOutputs,
        settings: &DomainSettings,
    ) -> Result<DomainController, ControlError> {
        check_su(model, domain, &outputs, &bezier)?;
        let mut ws = Workspace::new(model, &domain.contacts)?;
        let stage = DomainStage::su(&mut ws, model, domain, plan, polygon, outputs, bezier, settings)?;
        Self::new(stage, ws, settings)
    }

    /// The SP controller: standing on both feet, the ZMP in SP_feet, the set-point outputs of
    /// eq. 35 held at their values in `target_q` (18), the joints kept in the model's limits at
    /// t + dt. The QP is set up at rest at `target_q`.
    pub fn sp(
        model: &Model,
        plan: &Plan,
        target_q: &[f64],
        settings: &DomainSettings,
        sp: &SpSettings,
    ) -> Result<DomainController, ControlError> {
        check_finite("target_q", target_q, NV)?;
        sp.validate()?;
        OutputSet::SetPoint.check_model(model)?;
        let mut ws = Workspace::new(model, &SP_CONTACTS)?;
        let stage = DomainStage::sp(&mut ws, model, plan, target_q, settings, sp)?;
        Self::new(stage, ws, settings)
    }

    /// The controller running `stage` on `ws` (at the stage's set-up values).
    fn new(stage: Box<DomainStage>, ws: Box<Workspace>, settings: &DomainSettings) -> Result<Self, ControlError> {
        let solvers = Solvers::new(&stage, &ws, settings)?;
        Ok(DomainController { stage, ws, solvers, command: DomainCommand::empty(), qddot: SVector::zeros() })
    }

    /// Switches to the parked stage `next` (started by the caller: [`DomainController::start_parked`]
    /// or [`DomainController::continue_parked`]) and returns the one that ran, parked, with
    /// whether the switch succeeded (an embedded solver that cannot take the stage's QP: never
    /// after a successful set-up). `continues`: the command carries over (the same domain under
    /// another polygon, Appendix D-1); otherwise it starts empty. Allocation-free.
    pub(crate) fn switch(
        &mut self,
        next: Box<DomainStage>,
        continues: bool,
    ) -> (Box<DomainStage>, Result<(), ControlError>) {
        let mut old = core::mem::replace(&mut self.stage, next);
        self.activate();
        let done = match self.stage.solvers.as_mut() {
            Some(own) => {
                core::mem::swap(&mut self.solvers, own);
                Ok(())
            }
            None => self.solvers.start(&self.stage, &mut self.ws.pattern),
        };
        old.solvers = self.stage.solvers.take();
        if !continues {
            self.command = DomainCommand::empty();
        }
        self.qddot = SVector::zeros();
        (old, done)
    }

    /// Builds a parked stage on this controller's workspace (it then holds the stage's set-up
    /// values; [`DomainController::activate`] restores the live stage's layout): `build`
    /// makes it; the solvers are the stage's own (Clarabel) or made room for (embedded).
    pub(crate) fn park(
        &mut self,
        build: impl FnOnce(&mut Workspace) -> Result<Box<DomainStage>, ControlError>,
        settings: &DomainSettings,
    ) -> Result<Box<DomainStage>, ControlError> {
        let mut stage = build(&mut self.ws)?;
        if settings.backend == QpBackend::Embedded {
            self.solvers.reserve(&stage, &self.ws);
        } else {
            stage.solvers = Some(Solvers::new(&stage, &self.ws, settings)?);
        }
        Ok(stage)
    }

    /// The first stage of a motion on a new workspace of `model` with `contacts` (the stage's):
    /// `build` makes it.
    pub(crate) fn first_stage(
        model: &Model,
        contacts: &[Contact],
        build: impl FnOnce(&mut Workspace) -> Result<Box<DomainStage>, ControlError>,
        settings: &DomainSettings,
    ) -> Result<DomainController, ControlError> {
        let mut ws = Workspace::new(model, contacts)?;
        let stage = build(&mut ws)?;
        Self::new(stage, ws, settings)
    }

    /// Makes the workspace the live stage's (its contacts' layout, its reduced pattern), after
    /// [`DomainController::park`] or a switch. Allocation-free.
    pub(crate) fn activate(&mut self) {
        let scratch = self.stage.asm.reduction.scratch();
        self.ws.activate(self.stage.asm.layout, &self.stage.asm.rows, Some(scratch));
        self.stage.asm.reduction.fill_pattern(&mut self.ws.pattern);
    }

    /// [`DomainController::start`] for the parked stage `next` (it uses this controller's
    /// workspace as scratch). Allocation-free.
    pub(crate) fn start_parked(
        &mut self,
        next: &mut DomainStage,
        t0: f64,
        q: &[f64],
        qdot: &[f64],
        mode: Reanchor,
    ) -> Result<(), ControlError> {
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        let Workspace { model, elim, terms, .. } = &mut *self.ws;
        next.asm.reference.start(model, elim.data_mut(), t0, q, qdot, mode, terms)
    }

    /// [`DomainController::continue_from`] for the parked stage `next` from the live one (the
    /// command carries over in [`DomainController::switch`]). Allocation-free.
    pub(crate) fn continue_parked(&self, next: &mut DomainStage) -> Result<(), ControlError> {
        if !next.asm.reference.continue_from(&self.stage.asm.reference) {
            return Err(ControlError::BadSetting { field: "continue_from: not the same SU domain" });
        }
        Ok(())
    }

    /// One tick at time `t` (motion time, s) and state (q, qdot) (18 each, finite): assemble the
    /// QP, solve it (with the fallbacks of the module docs), return the command. A non-finite or
    /// mis-sized input is an error before anything is computed (the last command stays); a
    /// failure of the model terms likewise.
    pub fn step(&mut self, t: f64, q: &[f64], qdot: &[f64]) -> Result<&DomainCommand, ControlError> {
        self.run(t, q, qdot, None, None)
    }

    /// As [`DomainController::step`], with `observer` updated on this tick's `readings` and its
    /// joint-torque estimate in the QP's dynamics ([`super::disturbance`]); `None`: the force
    /// sensors failed, the last estimate is held.
    pub fn step_observed(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        observer: &mut DisturbanceObserver,
        readings: Option<&ForceReadings<'_>>,
    ) -> Result<&DomainCommand, ControlError> {
        self.run(t, q, qdot, None, Some((observer, readings)))
    }

    /// As [`DomainController::step`], but imposing the output acceleration `command` (ny entries)
    /// in place of the law's Y (y and ydot are still evaluated and reported): for tests that
    /// separate the formulation from the Bezier fit, and for callers with their own output law.
    pub fn step_with_output_acceleration(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        command: &[f64],
    ) -> Result<&DomainCommand, ControlError> {
        check_finite("command", command, self.stage.asm.ny)?;
        self.run(t, q, qdot, Some(command), None)
    }

    fn run(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        command: Option<&[f64]>,
        observed: Option<(&mut DisturbanceObserver, Option<&ForceReadings<'_>>)>,
    ) -> Result<&DomainCommand, ControlError> {
        if !t.is_finite() {
            return Err(ControlError::NonFinite { arg: "t", index: 0 });
        }
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        let last = (self.command.u, self.command.zeta);
        self.stage.asm.assemble(&mut self.ws, t, q, qdot, command, None, true, observed)?;
        let mut iterations = 0;
        let soft_law = self.stage.soft_outputs;
        let mut solved = !soft_law && self.solve_main(&mut iterations)?;
        let mut fallback = Fallback::None;
        if !solved && !soft_law {
            fallback = Fallback::LastOutput;
            self.stage.asm.set_cost_reference(&mut self.ws, Some(last));
            solved = self.solve_main(&mut iterations)?;
        }
        if !solved {
            // With soft outputs this QP is the law itself, not a fallback.
            if !soft_law {
                fallback = Fallback::SoftEquality;
            }
            self.stage.asm.fill_soft(&mut self.ws);
            let soft = self.solvers.soft(&self.stage, &mut self.ws.pattern)?;
            soft.update(&self.stage.asm.soft_data(&self.ws))?;
            if let Some(x) = solved_x(soft, None, &mut iterations, &mut self.command.status)? {
                self.finish(&x);
                solved = true;
            }
        }
        if !solved {
            fallback = Fallback::Hold;
            let mut x = SVector::<f64, NQP>::zeros();
            x.as_mut_slice()[..NU].copy_from_slice(&last.0);
            x.as_mut_slice()[NU..].copy_from_slice(&last.1);
            self.finish(&x);
        }
        self.command.iterations = iterations;
        self.command.fallback = fallback;
        Ok(&self.command)
    }

    /// Solves the law's QP; on success writes the command (not its status fields but `status`).
    fn solve_main(&mut self, iterations: &mut u32) -> Result<bool, ControlError> {
        if !self.stage.asm.reduce(&mut self.ws) {
            self.command.status = QpStatus::NumericalError;
            return Ok(false);
        }
        let Some(qp) = self.solvers.law(&self.stage, &mut self.ws.pattern)? else { return Ok(false) };
        let asm = &self.stage.asm;
        qp.update(&asm.reduced_data(&self.ws))?;
        match solved_x(qp, Some(&asm.reduction), iterations, &mut self.command.status)? {
            Some(x) => {
                self.finish(&x);
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Writes the command of x (u clamped to the torque bounds: a solved QP meets them to its
    /// tolerance; the clamp makes it exact).
    fn finish(&mut self, x: &SVector<f64, NQP>) {
        let (asm, ws) = (&self.stage.asm, &*self.ws);
        let gamma = ws.elim.gamma(x);
        self.qddot = ws.elim.qddot(x);
        let c = &mut self.command;
        for (i, u) in c.u.iter_mut().enumerate() {
            *u = x[i].clamp(-asm.torque_max[i], asm.torque_max[i]);
        }
        c.zeta.copy_from_slice(&x.as_slice()[NU..]);
        c.gamma.copy_from_slice(gamma.as_slice());
        let zeta_world = ws.elim.torso_rotation() * Vector3::new(c.zeta[0], c.zeta[1], c.zeta[2]);
        c.zmp = zmp(&ws.elim, gamma.as_slice(), &zeta_world).unwrap_or([f64::NAN; 2]);
        c.y = [0.0; MAX_OUTPUTS];
        c.ydot = [0.0; MAX_OUTPUTS];
        c.y[..asm.ny].copy_from_slice(ws.tracking.y());
        c.ydot[..asm.ny].copy_from_slice(ws.tracking.ydot());
    }

    /// Re-anchors an SU domain's Bezier at `t0` on the state (q, qdot) (Appendix D: y(t0) = 0;
    /// `mode` says what happens to the rate) and, for SP, clears the integral. Allocation-free.
    pub fn start(&mut self, t0: f64, q: &[f64], qdot: &[f64], mode: Reanchor) -> Result<(), ControlError> {
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        let Workspace { model, elim, terms, .. } = &mut *self.ws;
        self.stage.asm.reference.start(model, elim.data_mut(), t0, q, qdot, mode, terms)
    }

    /// Turns an SU domain's Bezier back to its start at `t0` and re-anchors it on (q, qdot): the
    /// safe abort's return to the seat ([`super::abort`]; at least `min_duration` s). Returns when
    /// the way back ends, s. The law, the contacts and the QP stay the stage's. Allocation-free.
    pub fn reverse(
        &mut self,
        t0: f64,
        q: &[f64],
        qdot: &[f64],
        mode: Reanchor,
        min_duration: f64,
    ) -> Result<f64, ControlError> {
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        let Workspace { model, elim, terms, .. } = &mut *self.ws;
        self.stage.asm.reference.reverse(model, elim.data_mut(), t0, q, qdot, mode, min_duration, terms)
    }

    /// [`DomainController::reverse`] for the parked stage `next` (it uses this controller's
    /// workspace as scratch). Allocation-free.
    pub(crate) fn reverse_parked(
        &mut self,
        next: &mut DomainStage,
        t0: f64,
        q: &[f64],
        qdot: &[f64],
        mode: Reanchor,
        min_duration: f64,
    ) -> Result<f64, ControlError> {
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        let Workspace { model, elim, terms, .. } = &mut *self.ws;
        next.asm.reference.reverse(model, elim.data_mut(), t0, q, qdot, mode, min_duration, terms)
    }

    /// Takes over the reference of `other` (an SU controller of the same domain with another
    /// polygon): the re-anchored Bezier and its start, without resetting t_bez (Appendix D-1),
    /// and its last command as the fallback's last output. Allocation-free.
    pub fn continue_from(&mut self, other: &DomainController) -> Result<(), ControlError> {
        if !self.stage.asm.reference.continue_from(&other.stage.asm.reference) {
            return Err(ControlError::BadSetting { field: "continue_from: not the same SU domain" });
        }
        self.command = other.command;
        Ok(())
    }

    /// The phase t_bez of an SU domain at `t` (eq. 45); `None` for SP.
    pub fn phase(&self, t: f64) -> Option<f64> {
        self.stage.phase(t)
    }

    /// Seeds the last command (the fallback's last output), e.g. at a domain switch.
    pub fn set_last_command(&mut self, u: &[f64; NU], zeta: &[f64; 3]) {
        self.command.u = *u;
        self.command.zeta = *zeta;
    }

    /// SU or SP.
    pub fn law(&self) -> Law {
        self.stage.law
    }

    /// The last command.
    pub fn command(&self) -> &DomainCommand {
        &self.command
    }

    /// The accelerations qddot(x) the last solution implies (eq. 1-2 with its u, zeta).
    pub fn expected_qddot(&self) -> &SVector<f64, NV> {
        &self.qddot
    }

    /// The output acceleration Y the last tick imposed (ny).
    pub fn output_acceleration(&self) -> &[f64] {
        &self.ws.y_cmd[..self.stage.asm.ny]
    }

    /// The outputs evaluated at the last tick's state: h0, J_h, Jdot_h qdot.
    pub fn output_terms(&self) -> &OutputTerms {
        &self.ws.terms
    }

    /// The dynamics terms and the elimination at the last tick's state.
    pub fn elimination(&self) -> &ContactElimination {
        &self.ws.elim
    }

    /// The wrench rows of the last tick.
    pub fn contact_rows(&self) -> &ContactRows {
        &self.ws.rows
    }

    /// The interpolated feedforward (u*, zeta*) at `t` (SU); zeros for SP.
    pub fn feedforward(&self, t: f64) -> ([f64; NU], [f64; 3]) {
        self.stage.asm.reference.feedforward(t)
    }

    /// The fixed pattern of the QP Clarabel solves: the law's with its equality rows
    /// eliminated (over 15 - ny variables, no equality rows; see `reduction`).
    pub fn pattern(&self) -> &QpPattern {
        &self.ws.pattern
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        self.stage.asm.ny
    }

    /// The world height of frame `id` at `q` (18), m, on the workspace's model (its data as
    /// scratch: a tick recomputes what it needs). Allocation-free.
    pub fn frame_height(&mut self, q: &[f64], id: FrameId) -> Result<f64, ControlError> {
        check_finite("q", q, NV)?;
        let Workspace { model, elim, .. } = &mut *self.ws;
        Ok(frame_placement(model, elim.data_mut(), q, id)?.translation.z)
    }

    /// The SP set point (eq. 35's six values in the target posture); `None` for SU.
    pub fn set_point(&self) -> Option<&[f64; MAX_OUTPUTS]> {
        self.stage.asm.reference.set_point_target()
    }
}

/// The polygon the controller keeps the ZMP in for a domain's `zmp_polygon`: the real support
/// polygon, SP_both for `sp_both_opt` and SP_feet for `sp_feet_opt`. The optimisation plans
/// inside the shrunk `_opt` polygons (Table 10) so that the controller has that margin to
/// correct in: the nominal crouch motion rides the edge of SP_feet_opt for its first 0.2 s of
/// standing extend, and a controller held to the same edge finds its QP infeasible as soon as
/// the state is off the optimum by a hair.
pub fn support_polygon(polygons: &SupportPolygons, polygon: ZmpPolygon) -> &[[f64; 2]] {
    match polygon {
        ZmpPolygon::SpBothOpt => &polygons.sp_both,
        ZmpPolygon::SpFeetOpt => &polygons.sp_feet,
    }
}

/// Solves `qp`: Some(x) when usable (expanded by `reduction` when it solves the reduced QP),
/// None when not solved; a refused solve is an error. Adds the iterations and records the
/// status.
fn solved_x(
    qp: &mut QpSolver,
    reduction: Option<&Reduction>,
    iterations: &mut u32,
    status: &mut QpStatus,
) -> Result<Option<SVector<f64, NQP>>, ControlError> {
    match qp.solve() {
        Ok(sol) => {
            *iterations += sol.iterations;
            *status = sol.status;
            let mut x = SVector::<f64, NQP>::zeros();
            match reduction {
                Some(r) => r.expand(sol.x, &mut x),
                None => x.as_mut_slice().copy_from_slice(sol.x),
            }
            Ok(Some(x))
        }
        Err(QpError::NotSolved { status: s, iterations: n }) => {
            *iterations += n;
            *status = s;
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}
